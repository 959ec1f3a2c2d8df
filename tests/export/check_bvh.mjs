// Loads the exporter's BVH files with three.js BVHLoader (no DOM needed:
// parse() takes the text), plays frame 0 through an AnimationMixer, and
// compares each joint's world position (bone.matrixWorld) with the world
// forward-kinematics positions the C++ side wrote to expected.json.
//
// Usage: node check_bvh.mjs <expected.json> [tolerance metres, default 0.001]
import { readFileSync } from 'node:fs';
import path from 'node:path';

import {
  distance,
  importModule,
  requireInstalled,
  withoutConsoleComplaints,
} from './node_deps.mjs';

requireInstalled('three');
const THREE = await importModule('three/build/three.module.js');
const { BVHLoader } = await importModule('three/examples/jsm/loaders/BVHLoader.js');

const expectedFile = process.argv[2];
const tolerance = Number(process.argv[3] ?? 0.001);
const expected = JSON.parse(readFileSync(expectedFile, 'utf8'));
const folder = path.dirname(expectedFile);

let failed = false;
for (const c of expected.cases) {
  const text = readFileSync(path.join(folder, c.bvh), 'utf8');
  const { skeleton, clip } = withoutConsoleComplaints(`BVHLoader on ${c.bvh}`, () =>
    new BVHLoader().parse(text),
  );
  const root = skeleton.bones[0];
  const mixer = new THREE.AnimationMixer(root);
  mixer.clipAction(clip).play();
  mixer.update(0);
  root.updateMatrixWorld(true);

  const names = Object.keys(c.joints);
  const bones = new Map(skeleton.bones.filter((b) => b.name !== 'ENDSITE').map((b) => [b.name, b]));
  const problems = [];
  if (bones.size !== names.length) problems.push(`${bones.size} joints, expected ${names.length}`);
  let worst = 0;
  for (const name of names) {
    const bone = bones.get(name);
    if (!bone) {
      problems.push(`no joint ${name}`);
      continue;
    }
    const world = new THREE.Vector3().setFromMatrixPosition(bone.matrixWorld);
    const d = distance(world, c.joints[name]);
    worst = Math.max(worst, d);
    if (!(d <= tolerance)) {
      problems.push(`${name} at ${world.toArray().map((v) => v.toFixed(4))}, expected ` +
        `${c.joints[name].map((v) => v.toFixed(4))} (${(d * 1000).toFixed(3)} mm off)`);
    }
  }
  console.log(`${c.bvh}: ${bones.size} joints, ${clip.tracks.length} tracks, ` +
    `worst joint error ${(worst * 1000).toFixed(4)} mm` + (problems.length ? ' FAILED' : ''));
  for (const p of problems) console.log(`  ${p}`);
  if (problems.length) failed = true;
}
process.exit(failed ? 1 : 0);
