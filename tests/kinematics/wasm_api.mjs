// The typed JS API of the WebAssembly build (wasm/mannequin_kinematics.mjs):
// layout, limits, FK, solving with goals and pins, handles, errors.
//
// Usage: node wasm_api.mjs WASM_DIR
import assert from "node:assert/strict";
import path from "node:path";
import test from "node:test";
import { pathToFileURL } from "node:url";

const wasmDir = process.argv[2];
if (!wasmDir) {
  console.error("usage: node wasm_api.mjs WASM_DIR");
  process.exit(2);
}
const api = await import(pathToFileURL(path.join(wasmDir, "mannequin_kinematics.mjs")).href);
const kin = await api.loadKinematics();
const DEG = Math.PI / 180;

function standing(m) {
  m.resetToTPose();
  m.setTranslation([0, m.pelvisHeight(), 0]);
  for (const side of ["left", "right"]) {
    m.setAnatomicalAngles(`${side}_shoulder`, { flexion: 0.1, abduction: -1.3 });
    m.setAnatomicalAngles(`${side}_elbow`, { flexion: 0.3 });
  }
}

function distance(a, b) {
  return Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

test("the skeleton layout is SMPL's", () => {
  assert.equal(kin.jointCount, 24);
  assert.equal(kin.jointNames[0], "pelvis");
  assert.equal(kin.jointNames[20], "left_wrist");
  assert.equal(kin.jointNames[23], "right_hand");
  assert.equal(kin.jointParents[0], -1);
  assert.equal(kin.jointParents[kin.jointIndex("left_elbow")], kin.jointIndex("left_shoulder"));
  assert.equal(kin.mirroredJoints[kin.jointIndex("left_knee")], kin.jointIndex("right_knee"));
  assert.throws(() => kin.jointIndex("left_tentacle"), /unknown joint "left_tentacle".*left_wrist/);
  assert.throws(() => kin.jointIndex(24), api.KinematicsError);
});

test("limits are queried in radians with unit axes", () => {
  const elbow = kin.jointRange("left_elbow");
  assert.ok(elbow.limited);
  assert.deepEqual(elbow.abduction, [0, 0]);
  assert.ok(Math.abs(elbow.flexion[1] - 150 * DEG) < 1e-12);
  assert.equal(kin.jointRange("pelvis").limited, false);
  const axes = kin.jointAxes("left_shoulder");
  for (const axis of Object.values(axes)) assert.ok(Math.abs(Math.hypot(...axis) - 1) < 1e-12);
});

test("a bad shape, pose or option is a KinematicsError that says why", () => {
  assert.throws(() => kin.createMannequin({ stature: 3 }), /stature/);
  const m = kin.createMannequin();
  assert.throws(() => m.setPose({ axisAngle: new Array(71).fill(0) }), /72 numbers/);
  assert.throws(() => m.setOptions({ maxIterations: 0 }), /max_iterations/);
  assert.throws(() => m.setOptions({ speed: 2 }), /unknown option speed/);
  assert.throws(() => m.solve({ goals: [{ joint: "head" }] }), /position, an orientation or an image/);
  assert.throws(() => m.solve({ goals: [{ joint: "head", position: [0, 1, 0], weight: 0 }] }), /weight/);
  m.dispose();
  assert.throws(() => m.jointPositions(), /disposed/);
});

test("set and get the pose; FK of the T-pose is the rest skeleton moved", () => {
  const m = kin.createMannequin({ stature: 1.9, armLength: 1.1 });
  assert.equal(m.shape.stature, 1.9);
  const axisAngle = new Float64Array(72);
  axisAngle[3 * kin.jointIndex("left_knee")] = 0.5;
  m.setPose({ axisAngle, translation: [0.1, 1.0, -0.2] });
  const pose = m.getPose();
  assert.ok(Math.abs(pose.axisAngle[3 * kin.jointIndex("left_knee")] - 0.5) < 1e-12);
  assert.deepEqual(pose.translation, [0.1, 1.0, -0.2]);
  m.resetToTPose();
  const rest = m.restPositions();
  const positions = m.jointPositions();
  for (let j = 0; j < 24; j++) {
    for (let k = 0; k < 3; k++) assert.ok(Math.abs(positions[3 * j + k] - rest[3 * j + k] - pose.translation[k]) < 1e-12);
  }
  const rotations = m.jointRotations();
  assert.equal(rotations.length, 96);
  assert.equal(rotations[3], 1); // identity quaternion, w last
  m.dispose();
});

test("a reachable hand goal is met with the feet pinned and the limits kept", () => {
  const m = kin.createMannequin();
  standing(m);
  const pins = ["left_ankle", "right_ankle", "left_foot", "right_foot"].map((joint) => ({ joint, position: m.jointPosition(joint) }));
  const target = [0.35, 1.35, 0.35];
  const result = m.solve({ goals: [{ joint: "left_wrist", position: target }], pins });
  assert.ok(result.goalErrors[0] < 1e-3, `wrist misses by ${result.goalErrors[0]}`);
  assert.ok(distance(m.jointPosition("left_wrist"), target) < 1e-3);
  for (const [i, pin] of pins.entries()) {
    assert.ok(distance(m.jointPosition(pin.joint), pin.position) < 1e-3, `${pin.joint} moved`);
    assert.ok(result.pinErrors[i] < 1e-3);
  }
  assert.ok(result.converged);
  assert.ok(m.withinLimits());
  m.dispose();
});

test("a drag follows the pointer frame by frame without leaving the limits", () => {
  const m = kin.createMannequin();
  standing(m);
  m.setOptions({ restarts: 0 });
  const pins = ["left_ankle", "right_ankle"].map((joint) => ({ joint, position: m.jointPosition(joint) }));
  const start = m.jointPosition("right_wrist");
  let worst = 0;
  for (let frame = 1; frame <= 150; frame++) {
    const goal = [start[0] - 0.002 * frame, start[1] + 0.004 * frame, start[2] + 0.002 * frame];
    const result = m.solve({ goals: [{ joint: "right_wrist", position: goal }], pins });
    worst = Math.max(worst, result.goalErrors[0]);
    assert.ok(m.withinLimits(), `frame ${frame} left the limits`);
  }
  assert.ok(worst < 1e-3, `worst miss ${worst}`);
  for (const pin of pins) assert.ok(distance(m.jointPosition(pin.joint), pin.position) < 1e-3);
  m.dispose();
});

test("an unreachable goal stretches the arm towards it, within the limits", () => {
  const m = kin.createMannequin();
  standing(m);
  const shoulder = m.jointPosition("left_shoulder");
  const direction = [0.5, 0.4, 0.77];
  const norm = Math.hypot(...direction);
  const goal = direction.map((d, k) => shoulder[k] + (2 * d) / norm);
  const result = m.solve({ goals: [{ joint: "left_wrist", position: goal }], freeJoints: ["left_shoulder", "left_elbow"], freeTranslation: false });
  const rest = m.restPositions();
  const arm = Math.hypot(...[0, 1, 2].map((k) => rest[3 * 20 + k] - rest[3 * 16 + k]));
  assert.ok(Math.abs(result.goalErrors[0] - (2 - arm)) < 1e-3, `${result.goalErrors[0]} vs ${2 - arm}`);
  assert.equal(result.converged, false);
  assert.ok(m.withinLimits());
  m.dispose();
});

test("image goals through an orthographic camera", () => {
  const m = kin.createMannequin();
  standing(m);
  const target = kin.createMannequin();
  standing(target);
  target.setAnatomicalAngles("left_shoulder", { flexion: 1.0, abduction: -0.3 });
  target.setAnatomicalAngles("right_hip", { flexion: 0.5 });
  const c = Math.cos(0.3);
  const s = Math.sin(0.3);
  const camera = { rotation: [c, 0, s, 0, 1, 0, -s, 0, c], scale: 250, offset: [256, 400] };
  const project = (p) => [
    camera.offset[0] + camera.scale * (c * p[0] + s * p[2]),
    camera.offset[1] - camera.scale * p[1],
  ];
  const goals = kin.jointNames.map((joint) => ({ joint, image: project(target.jointPosition(joint)), camera }));
  const result = m.solve({ goals, reference: target.getPose() });
  assert.ok(Math.max(...result.goalErrors) < 0.5, `worst ${Math.max(...result.goalErrors)} px`);
  m.dispose();
  target.dispose();
});

test("FK handles: rotate with limits, mirror, symmetrise, reset", () => {
  const m = kin.createMannequin();
  m.rotateJoint("left_elbow", kin.jointAxes("left_elbow").flexion, 2.9, "parent");
  assert.ok(Math.abs(m.anatomicalAngles("left_elbow").flexion - 150 * DEG) < 1e-9);
  assert.ok(m.withinLimits());
  m.mirror();
  assert.ok(Math.abs(m.anatomicalAngles("right_elbow").flexion - 150 * DEG) < 1e-9);
  assert.ok(Math.abs(m.anatomicalAngles("left_elbow").flexion) < 1e-9);
  m.symmetrize("right");
  assert.ok(Math.abs(m.anatomicalAngles("left_elbow").flexion - 150 * DEG) < 1e-9);
  m.resetSubtree("left_shoulder");
  assert.ok(Math.abs(m.anatomicalAngles("left_elbow").flexion) < 1e-12);
  const before = m.jointPosition("right_wrist");
  m.rotateJoint("pelvis", [0, 1, 0], Math.PI / 2, "world");
  const after = m.jointPosition("right_wrist");
  assert.ok(Math.abs(after[2] - -before[0]) < 1e-9 && Math.abs(after[0] - before[2]) < 1e-9);
  assert.throws(() => m.rotateJoint("head", [0, 1, 0], 1, "sideways"), /frame/);
  m.dispose();
});

test("many goals grow the shared buffer safely", () => {
  const m = kin.createMannequin();
  standing(m);
  const goals = [];
  for (let k = 0; k < 200; k++) goals.push({ joint: "head", position: m.jointPosition("head"), weight: 1 });
  const result = m.solve({ goals });
  assert.equal(result.goalErrors.length, 200);
  assert.ok(Math.max(...result.goalErrors) < 1e-9);
  m.dispose();
});
