// Checks a pose JSON written by `mannequin ik`: the goal joints are where
// the goals asked (goal coordinates: relative to the INPUT pose's pelvis, in
// the file's frame) and the pinned joints did not move, both within 1 mm.
//
// Usage: node ik_cli_check.mjs IN.json OUT.json JOINT=x,y,z... --pin JOINT...
// (IN.json must list the joints' positions, as every file `mannequin` writes.)
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";

const [inPath, outPath, ...rest] = process.argv.slice(2);
const input = JSON.parse(readFileSync(inPath, "utf8"));
const output = JSON.parse(readFileSync(outPath, "utf8"));
const world = (doc, joint) => doc.joints[joint].position.map((v, k) => v + doc.transl[k]);
const inputPelvis = input.transl ?? [0, 0, 0];

assert.equal(output.format, "mannequin-pose/1");
assert.equal(output.name, input.name, "other keys are kept");
let pin = false;
for (const arg of rest) {
  if (arg === "--pin") {
    pin = true;
    continue;
  }
  let target;
  let joint;
  if (pin) {
    joint = arg;
    target = world(input, joint);
    pin = false;
  } else {
    const [name, coordinates] = arg.split("=");
    joint = name;
    target = coordinates.split(",").map(Number).map((v, k) => v + inputPelvis[k]);
  }
  const position = world(output, joint);
  const miss = Math.hypot(...position.map((v, k) => v - target[k]));
  console.log(`${joint}: ${(1e3 * miss).toFixed(3)} mm from its target`);
  assert.ok(miss < 1e-3, `${joint} is ${miss} m from ${target}`);
}
