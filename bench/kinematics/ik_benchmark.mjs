// The IK budget in WebAssembly under Node (architecture.md section 6): the
// drag of bench/kinematics/ik_benchmark.cpp (BM_DragFrame4Goals2Pins): the
// left wrist follows a 15 cm circle at 3 mm per frame, the right wrist, the
// head and the pelvis hold their places, both ankles are pinned; each solve
// starts from the previous frame. Prints the median and p95 per solve.
//
// Usage: node bench/kinematics/ik_benchmark.mjs [WASM_DIR=build/wasm] [FRAMES=3000]
import path from "node:path";
import { pathToFileURL } from "node:url";

const wasmDir = path.resolve(process.argv[2] ?? "build/wasm");
const frames = Number(process.argv[3] ?? 3000);
const { loadKinematics } = await import(pathToFileURL(path.join(wasmDir, "mannequin_kinematics.mjs")).href);
const kin = await loadKinematics();

function percentile(sorted, p) {
  return sorted[Math.min(sorted.length - 1, Math.floor(sorted.length * p))];
}

function drag({ overreach }) {
  const m = kin.createMannequin();
  m.setOptions({ restarts: 0 }); // a drag stays continuous
  m.setTranslation([0, m.pelvisHeight(), 0]);
  for (const side of ["left", "right"]) {
    m.setAnatomicalAngles(`${side}_shoulder`, { flexion: 0.1, abduction: -1.3 });
    m.setAnatomicalAngles(`${side}_elbow`, { flexion: 0.3 });
  }
  const wrist = m.jointPosition("left_wrist");
  const centre = [wrist[0], wrist[1] + 0.25, wrist[2] + (overreach ? 0.55 : 0.3)];
  const radius = 0.15;
  const held = ["right_wrist", "head", "pelvis"].map((joint) => ({ joint, position: m.jointPosition(joint) }));
  const pins = ["left_ankle", "right_ankle"].map((joint) => ({ joint, position: m.jointPosition(joint) }));
  const goals = [{ joint: "left_wrist", position: [centre[0] + radius, centre[1], centre[2]] }, ...held];
  m.solve({ goals, pins }); // onto the circle before timing
  const times = [];
  let iterations = 0;
  let worst = 0;
  let angle = 0;
  for (let frame = 0; frame < frames; frame++) {
    angle += 0.003 / radius;
    goals[0].position = [centre[0] + radius * Math.cos(angle), centre[1] + radius * Math.sin(angle), centre[2]];
    const t0 = performance.now();
    const result = m.solve({ goals, pins });
    times.push(performance.now() - t0);
    iterations += result.iterations;
    worst = Math.max(worst, result.goalErrors[0]);
  }
  m.dispose();
  times.sort((a, b) => a - b);
  return { median: percentile(times, 0.5), p95: percentile(times, 0.95), iterations: iterations / frames, worst };
}

for (const overreach of [false, true]) {
  const r = drag({ overreach });
  console.log(
    `wasm ${overreach ? "drag 4 goals 2 pins, overreach" : "drag 4 goals 2 pins"}: ` +
      `median ${r.median.toFixed(3)} ms, p95 ${r.p95.toFixed(3)} ms, ` +
      `${r.iterations.toFixed(2)} iterations/frame, worst miss ${(1e3 * r.worst).toFixed(2)} mm (${frames} frames)`,
  );
}
