// The page's state in one place, and undo as a stack of states.
//
// A Snapshot is immutable: every edit (a stroke, an erase, a clear, an IK
// drag, an FK turn, mirror, reset, choosing a depth reading, loading a
// session) makes a new one and pushes it. When the interpreter's answer for
// the sketch of the current snapshot arrives, it *amends* that snapshot (the
// pose and reading belong to the stroke that caused them), so one undo
// takes back the stroke and the pose it produced together.
import { DEFAULT_SHAPE, type ShapeJson } from "./body";

export type Vec2 = [number, number];
export type Vec3 = [number, number, number];

/** A stroke in sketch pixels (y down); pressure 0..1 and t seconds, per point. */
export interface Stroke {
  id: number;
  points: Vec2[];
  pressure?: number[];
  t?: number[];
}

export interface Sketch {
  /** the paper, sketch pixels */
  width: number;
  height: number;
  strokes: readonly Stroke[];
}

/**
 * A pose in the page's world frame: +Y up, floor y = 0, the figure drawn
 * facing the viewer faces +Z (the sketch's camera frame, lifted onto the
 * floor). axisAngle: 72 numbers, 24 joint-major SMPL axis-angle vectors
 * (joint 0 the global orientation); translation: the pelvis, metres.
 */
export interface PoseState {
  axisAngle: number[];
  translation: Vec3;
  shape: ShapeJson;
}

/** How the interpreter read the sketch: a part per stroke and the 2D joints. */
export interface Reading {
  /** the ids of the strokes that were read, in the order sent */
  strokeIds: number[];
  /** per read stroke: a body-part name or "unknown" */
  parts: string[];
  /** joint name -> [u, v] sketch pixels (the fitted joints) */
  joints: Record<string, Vec2>;
  /** joint name -> 0..1 */
  confidence: Record<string, number>;
  ms: number;
}

export interface AlternativePose {
  description: string;
  score: number;
  pose: PoseState;
}

export interface Snapshot {
  /** unique per snapshot; an interpretation is applied only to the snapshot it was asked for */
  id: number;
  /** what made it ("stroke", "erase", "ik", ...) */
  label: string;
  sketch: Sketch;
  pose: PoseState;
  reading: Reading | null;
  /** the readings to choose from: [0] as interpreted, then the depth alternatives */
  alternatives: AlternativePose[];
  alternativeIndex: number;
  /** the sketch changed since the pose was read from it (and no 3D edit took over) */
  needsReading: boolean;
}

let nextId = 1;
export function newSnapshotId(): number {
  return nextId++;
}

export function tPose(shape: ShapeJson = DEFAULT_SHAPE, height = 0): PoseState {
  return { axisAngle: new Array(72).fill(0), translation: [0, height, 0], shape: { ...shape } };
}

export function clonePose(pose: PoseState): PoseState {
  return { axisAngle: [...pose.axisAngle], translation: [...pose.translation] as Vec3, shape: { ...pose.shape } };
}

export class History {
  private states: Snapshot[];
  private index = 0;
  private readonly limit: number;

  constructor(initial: Snapshot, limit = 300) {
    this.states = [initial];
    this.limit = limit;
  }

  get current(): Snapshot {
    return this.states[this.index];
  }

  get canUndo(): boolean {
    return this.index > 0;
  }

  get canRedo(): boolean {
    return this.index < this.states.length - 1;
  }

  get position(): { index: number; length: number } {
    return { index: this.index, length: this.states.length };
  }

  /** A new state on top; anything that was undone is dropped. */
  push(changes: Partial<Omit<Snapshot, "id">> & { label: string }): Snapshot {
    const next: Snapshot = { ...this.current, ...changes, id: newSnapshotId() };
    this.states = this.states.slice(0, this.index + 1);
    this.states.push(next);
    if (this.states.length > this.limit) this.states.shift();
    this.index = this.states.length - 1;
    return next;
  }

  /** Changes the current state in place (the interpretation of its sketch). */
  amend(changes: Partial<Omit<Snapshot, "id" | "label">>): Snapshot {
    const next: Snapshot = { ...this.current, ...changes };
    this.states[this.index] = next;
    return next;
  }

  undo(): Snapshot | null {
    if (!this.canUndo) return null;
    this.index--;
    return this.current;
  }

  redo(): Snapshot | null {
    if (!this.canRedo) return null;
    this.index++;
    return this.current;
  }

  /** Starts over from one state (loading a session). */
  reset(state: Snapshot): void {
    this.states = [state];
    this.index = 0;
  }
}
