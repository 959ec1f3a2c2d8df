// WebAssembly vs native: runs every case the native fixture wrote
// (tests/kinematics/wasm_fixture.cpp) through the wasm build and checks
// that poses, joint positions and goal errors agree within 1e-6.
//
// Usage: node wasm_parity.mjs WASM_DIR FIXTURE.json
import assert from "node:assert/strict";
import { readFile } from "node:fs/promises";
import path from "node:path";
import test from "node:test";
import { pathToFileURL } from "node:url";

const [wasmDir, fixturePath] = process.argv.slice(2);
if (!wasmDir || !fixturePath) {
  console.error("usage: node wasm_parity.mjs WASM_DIR FIXTURE.json");
  process.exit(2);
}
const { loadKinematics } = await import(pathToFileURL(path.join(wasmDir, "mannequin_kinematics.mjs")).href);
const kin = await loadKinematics();
const fixture = JSON.parse(await readFile(fixturePath, "utf8"));
const TOLERANCE = 1e-6;
const SHAPE = ["stature", "armLength", "legLength", "shoulderWidth", "hipWidth", "headSize", "girth"];

function maxDifference(a, b, what) {
  assert.equal(a.length, b.length, `${what}: lengths differ`);
  let worst = 0;
  for (let k = 0; k < a.length; k++) worst = Math.max(worst, Math.abs(a[k] - b[k]));
  return worst;
}

// Axis-angle vectors near angle pi can flip sign between platforms; compare
// the rotations (as quaternions up to sign) instead of the raw numbers.
function rotationDifference(aa1, aa2) {
  let worst = 0;
  for (let j = 0; j < 24; j++) {
    const q1 = quaternion(aa1.slice(3 * j, 3 * j + 3));
    const q2 = quaternion(aa2.slice(3 * j, 3 * j + 3));
    const sign = q1[0] * q2[0] + q1[1] * q2[1] + q1[2] * q2[2] + q1[3] * q2[3] < 0 ? -1 : 1;
    // |q1 - q2| = 2 sin(angle / 4): precise for small angles, unlike acos(q1 . q2).
    const chord = Math.hypot(...q1.map((v, k) => v - sign * q2[k]));
    worst = Math.max(worst, 4 * Math.asin(Math.min(1, chord / 2)));
  }
  return worst;
}

function quaternion([x, y, z]) {
  const angle = Math.hypot(x, y, z);
  if (angle < 1e-12) return [x / 2, y / 2, z / 2, 1];
  const s = Math.sin(angle / 2) / angle;
  return [x * s, y * s, z * s, Math.cos(angle / 2)];
}

// The C API's goal records back to the wrapper's goal objects.
function goalObject(record) {
  const [kind, joint, weight] = record;
  if (kind === 0) return { goal: { joint, weight, position: record.slice(3, 6) } };
  if (kind === 1) return { goal: { joint, weight, orientation: record.slice(3, 7) } };
  if (kind === 2) {
    return {
      goal: {
        joint,
        weight,
        image: record.slice(3, 5),
        camera: { rotation: record.slice(5, 14), scale: record[14], offset: record.slice(15, 17) },
      },
    };
  }
  return { pin: { joint, weight, position: record.slice(3, 6) } };
}

for (const c of fixture.cases) {
  test(`IK case ${c.name} matches native`, () => {
    const m = kin.createMannequin(Object.fromEntries(SHAPE.map((name, k) => [name, c.shape[k]])));
    m.setOptions(c.options);
    m.setPose(c.start);
    const goals = [];
    const pins = [];
    for (const record of c.goals) {
      const { goal, pin } = goalObject(record);
      if (goal) goals.push(goal);
      else pins.push(pin);
    }
    // The records put goals before pins in every case, as solve() returns them.
    const request = { goals, pins, freeJoints: c.freeJoints, freeTranslation: c.freeTranslation };
    if (c.reference) request.reference = c.reference;
    const first = [...goals[0].position ?? []];
    let result;
    for (let frame = 1; frame <= c.frames; frame++) {
      if (c.frames > 1) goals[0].position = first.map((v, k) => v + frame * c.dragStep[k]);
      result = m.solve(request);
    }
    const pose = m.getPose();
    const rotation = rotationDifference(pose.axisAngle, c.result.axisAngle);
    const translation = maxDifference(pose.translation, c.result.translation, "translation");
    const positions = maxDifference(m.jointPositions(), c.positions, "positions");
    const errors = maxDifference([...result.goalErrors, ...result.pinErrors], c.errors, "errors");
    console.log(
      `${c.name}: rotation ${rotation.toExponential(1)} rad, positions ${positions.toExponential(1)} m, ` +
        `errors ${errors.toExponential(1)}, iterations wasm ${result.iterations} native ${c.iterations}`,
    );
    assert.ok(rotation < TOLERANCE, `rotations differ by ${rotation}`);
    assert.ok(translation < TOLERANCE, `translations differ by ${translation}`);
    assert.ok(positions < TOLERANCE, `joint positions differ by ${positions}`);
    assert.ok(errors < TOLERANCE, `goal errors differ by ${errors}`);
    assert.equal(result.converged, c.converged);
    assert.ok(m.withinLimits());
    m.dispose();
  });
}

test("FK handles match native", () => {
  const m = kin.createMannequin();
  let previous = fixture.handles.start;
  for (const step of fixture.handles.steps) {
    m.setPose(previous);
    if (step.op === "rotateJoint") m.rotateJoint(step.joint, step.axis, step.angle, step.frame);
    else if (step.op === "mirror") m.mirror();
    else if (step.op === "symmetrize") m.symmetrize(step.source);
    else if (step.op === "resetSubtree") m.resetSubtree(step.joint);
    else assert.fail(`unknown op ${step.op}`);
    const pose = m.getPose();
    const difference = rotationDifference(pose.axisAngle, step.after.axisAngle);
    assert.ok(difference < TOLERANCE, `${step.op}: rotations differ by ${difference}`);
    assert.ok(maxDifference(pose.translation, step.after.translation, "translation") < TOLERANCE);
    previous = step.after;
  }
  m.dispose();
});
