// Loads the exporter's GLB files with three.js GLTFLoader under Node (no
// textures, so no DOM is needed) and checks what a three.js viewer would
// show: each joint bone's world position equals world forward kinematics,
// and the skinned mesh's bounding box (vertices through the skeleton, as
// the GPU skins them) equals the bounds of body::posedMesh.
//
// Usage: node check_glb_three.mjs <expected.json> [tolerance metres, default 0.001]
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
const { GLTFLoader } = await importModule('three/examples/jsm/loaders/GLTFLoader.js');

const expectedFile = process.argv[2];
const tolerance = Number(process.argv[3] ?? 0.001);
const expected = JSON.parse(readFileSync(expectedFile, 'utf8'));
const folder = path.dirname(expectedFile);

function parseGlb(bytes) {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  return new Promise((resolve, reject) => new GLTFLoader().parse(buffer, '', resolve, reject));
}

let failed = false;
for (const c of expected.cases) {
  const gltf = await withoutConsoleComplaints(`GLTFLoader on ${c.glb}`, () =>
    parseGlb(readFileSync(path.join(folder, c.glb))),
  );
  const scene = gltf.scene;
  scene.updateMatrixWorld(true);
  const problems = [];

  let worstJoint = 0;
  for (const [name, position] of Object.entries(c.joints)) {
    const bone = scene.getObjectByName(name);
    if (!bone || !bone.isBone) {
      problems.push(`no bone ${name}`);
      continue;
    }
    const world = new THREE.Vector3().setFromMatrixPosition(bone.matrixWorld);
    worstJoint = Math.max(worstJoint, distance(world, position));
  }
  if (!(worstJoint <= tolerance)) problems.push(`joint off by ${(worstJoint * 1000).toFixed(3)} mm`);

  const meshes = [];
  scene.traverse((o) => o.isSkinnedMesh && meshes.push(o));
  if (meshes.length === 0) problems.push('no skinned mesh');
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  let vertices = 0;
  for (const mesh of meshes) {
    mesh.skeleton.update();
    if (mesh.skeleton.bones.length !== Object.keys(c.joints).length) {
      problems.push(`skin has ${mesh.skeleton.bones.length} bones`);
    }
    const count = mesh.geometry.attributes.position.count;
    for (let i = 0; i < count; ++i) {
      box.expandByPoint(mesh.getVertexPosition(i, v).applyMatrix4(mesh.matrixWorld));
    }
    vertices += count;
  }
  const boundsError = Math.max(distance(box.min, c.mesh_min), distance(box.max, c.mesh_max));
  if (meshes.length && !(boundsError <= tolerance)) {
    problems.push(`skinned bounds [${box.min.toArray().map((x) => x.toFixed(4))}]..` +
      `[${box.max.toArray().map((x) => x.toFixed(4))}], expected [${c.mesh_min.map((x) => x.toFixed(4))}]..` +
      `[${c.mesh_max.map((x) => x.toFixed(4))}]`);
  }
  console.log(`${c.glb}: ${meshes.length} skinned meshes, ${vertices} vertices; worst joint error ` +
    `${(worstJoint * 1000).toFixed(4)} mm, skinned bounds error ${(boundsError * 1000).toFixed(4)} mm` +
    (problems.length ? ' FAILED' : ''));
  for (const p of problems) console.log(`  ${p}`);
  if (problems.length) failed = true;
}
process.exit(failed ? 1 : 0);
