// The bridge to the WebAssembly kinematics (wasm/mannequin_kinematics.mjs):
// one Mannequin that holds the page's current pose, FK turns clamped to the
// joint limits, IK drags with pins, mirror and reset. Everything is in the
// page's world frame (metres, +Y up, the figure faces +Z).
import { loadKinematics, type Kinematics, type Mannequin, type SolveResult } from "mannequin-kinematics";

import { JOINT_COUNT, JOINT_NAMES, JOINT_PARENTS, type ShapeJson } from "./body";
import type { PoseState, Vec3 } from "./state";

function camelShape(shape: ShapeJson) {
  return {
    stature: shape.stature,
    armLength: shape.arm_length,
    legLength: shape.leg_length,
    shoulderWidth: shape.shoulder_width,
    hipWidth: shape.hip_width,
    headSize: shape.head_size,
    girth: shape.girth,
  };
}

function sameShape(a: ShapeJson, b: ShapeJson): boolean {
  return (Object.keys(a) as (keyof ShapeJson)[]).every((k) => Math.abs(a[k] - b[k]) < 1e-12);
}

export interface DragState {
  joint: string;
  pins: { joint: string; position: number[] }[];
  /** the joints the drag may turn, and whether the body may move */
  freeJoints: string[];
  freeTranslation: boolean;
  result: SolveResult | null;
}

/**
 * The joints a handle drag turns. A hand moves its arm (collarbone to
 * wrist) and a foot its leg, as an animator's IK chain does; the head turns
 * the spine and neck; the hips move and turn the whole body (around the
 * pins). With `wholeBody` every joint may turn and the body may move.
 */
export function dragChain(joint: string, wholeBody: boolean): { freeJoints: string[]; freeTranslation: boolean } {
  const all = [...JOINT_NAMES];
  if (wholeBody || joint === "pelvis") return { freeJoints: all, freeTranslation: true };
  const side = joint.startsWith("left_") ? "left" : joint.startsWith("right_") ? "right" : null;
  if (side && joint.endsWith("_wrist")) {
    return {
      freeJoints: [`${side}_collar`, `${side}_shoulder`, `${side}_elbow`, `${side}_wrist`],
      freeTranslation: false,
    };
  }
  if (side && joint.endsWith("_ankle")) {
    return { freeJoints: [`${side}_hip`, `${side}_knee`, `${side}_ankle`], freeTranslation: false };
  }
  if (joint === "head" || joint === "neck") {
    return { freeJoints: ["spine1", "spine2", "spine3", "neck", "head"], freeTranslation: false };
  }
  return { freeJoints: all, freeTranslation: true };
}

export class PoseModel {
  readonly kin: Kinematics;
  private readonly m: Mannequin;
  private shape: ShapeJson;

  private constructor(kin: Kinematics, shape: ShapeJson) {
    this.kin = kin;
    this.shape = { ...shape };
    this.m = kin.createMannequin(camelShape(shape));
    // Every solve here follows a pointer: stay continuous, no restarts.
    this.m.setOptions({ restarts: 0, maxIterations: 60 });
  }

  static async create(shape: ShapeJson): Promise<PoseModel> {
    const kin = await loadKinematics();
    return new PoseModel(kin, shape);
  }

  /** Makes `pose` the current pose (and its shape the current shape). */
  apply(pose: PoseState): void {
    if (!sameShape(pose.shape, this.shape)) {
      this.m.setShape(camelShape(pose.shape));
      this.shape = { ...pose.shape };
    }
    this.m.setPose({ axisAngle: pose.axisAngle, translation: pose.translation });
  }

  /** The current pose. */
  read(): PoseState {
    const p = this.m.getPose();
    return { axisAngle: Array.from(p.axisAngle), translation: [...p.translation] as Vec3, shape: { ...this.shape } };
  }

  pelvisHeight(): number {
    return this.m.pelvisHeight();
  }

  /** 72 numbers: world joint positions, metres. */
  jointPositions(): Float64Array {
    return this.m.jointPositions();
  }

  jointWorld(joint: string | number): Vec3 {
    return this.m.jointPosition(joint);
  }

  /** 96 numbers: parent-relative quaternions [x, y, z, w]. */
  localRotations(): Float64Array {
    return this.m.localRotations();
  }

  /** 96 numbers: world joint-frame quaternions [x, y, z, w]. */
  worldRotations(): Float64Array {
    return this.m.jointRotations();
  }

  /** 72 numbers: each joint's rest offset from its parent (the pelvis: 0), metres. */
  restOffsets(): Float64Array {
    const rest = this.m.restPositions();
    const out = new Float64Array(72);
    for (let j = 1; j < JOINT_COUNT; j++) {
      const p = JOINT_PARENTS[j];
      for (let k = 0; k < 3; k++) out[3 * j + k] = rest[3 * j + k] - rest[3 * p + k];
    }
    return out;
  }

  withinLimits(tolerance = 1e-6): boolean {
    return this.m.withinLimits(tolerance);
  }

  /** Starts an IK drag of `joint`; the pins hold where they are now. */
  beginDrag(joint: string, pinned: string[], wholeBody = false): DragState {
    return {
      joint,
      pins: pinned.filter((p) => p !== joint).map((p) => ({ joint: p, position: Array.from(this.m.jointPosition(p)) })),
      ...dragChain(joint, wholeBody),
      result: null,
    };
  }

  /** One frame of a drag: the dragged joint toward `goal` (world metres), pins held, limits kept. */
  dragTo(drag: DragState, goal: Vec3): SolveResult {
    drag.result = this.m.solve({
      goals: [{ joint: drag.joint, position: goal }],
      pins: drag.pins,
      freeJoints: drag.freeJoints,
      freeTranslation: drag.freeTranslation,
    });
    return drag.result;
  }

  /**
   * Sets `start`, then turns `joint` by `angle` radians about the world
   * `axis` (its subtree swings with it), clamped to the joint's limits.
   */
  rotateFrom(start: PoseState, joint: string, axis: Vec3, angle: number): void {
    this.apply(start);
    if (Math.abs(angle) > 1e-9) this.m.rotateJoint(joint, axis, angle, "world");
  }

  mirror(): void {
    this.m.mirror();
  }

  resetToTPose(): void {
    this.m.resetToTPose();
  }

  /** Lowest joint height (a fallback for grounding when the mesh is not loaded). */
  lowestJointY(): number {
    const p = this.m.jointPositions();
    let min = Infinity;
    for (let j = 0; j < JOINT_COUNT; j++) min = Math.min(min, p[3 * j + 1]);
    return min;
  }
}
