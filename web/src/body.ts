// The SMPL 24-joint layout, the body-part names of the interpreter's
// stroke reading and their colours, and the joints that carry IK handles.
// (The wasm module reports the same layout; these constants let the sketch
// overlay and the session code run before it has loaded.)

export const JOINT_NAMES = [
  "pelvis",
  "left_hip",
  "right_hip",
  "spine1",
  "left_knee",
  "right_knee",
  "spine2",
  "left_ankle",
  "right_ankle",
  "spine3",
  "left_foot",
  "right_foot",
  "neck",
  "left_collar",
  "right_collar",
  "head",
  "left_shoulder",
  "right_shoulder",
  "left_elbow",
  "right_elbow",
  "left_wrist",
  "right_wrist",
  "left_hand",
  "right_hand",
] as const;
export type JointName = (typeof JOINT_NAMES)[number];

export const JOINT_PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21];

export const JOINT_COUNT = 24;

export function jointIndex(name: string): number {
  const j = (JOINT_NAMES as readonly string[]).indexOf(name);
  if (j < 0) throw new Error(`unknown joint "${name}"`);
  return j;
}

/** Body parts, in the order of the interpreter (body::BodyPart), with colours. */
export const PARTS: { name: string; label: string; colour: string }[] = [
  { name: "head", label: "head", colour: "#8c564b" },
  { name: "neck", label: "neck", colour: "#bcbd22" },
  { name: "upper_torso", label: "chest", colour: "#7f3f98" },
  { name: "lower_torso", label: "hips", colour: "#6b6b6b" },
  { name: "left_upper_arm", label: "left upper arm", colour: "#d62728" },
  { name: "right_upper_arm", label: "right upper arm", colour: "#1f5fbf" },
  { name: "left_forearm", label: "left forearm", colour: "#ff7f0e" },
  { name: "right_forearm", label: "right forearm", colour: "#17becf" },
  { name: "left_hand", label: "left hand", colour: "#e6b000" },
  { name: "right_hand", label: "right hand", colour: "#2ca02c" },
  { name: "left_thigh", label: "left thigh", colour: "#e377c2" },
  { name: "right_thigh", label: "right thigh", colour: "#3949ab" },
  { name: "left_shin", label: "left shin", colour: "#c2185b" },
  { name: "right_shin", label: "right shin", colour: "#00897b" },
  { name: "left_foot", label: "left foot", colour: "#a0522d" },
  { name: "right_foot", label: "right foot", colour: "#5b8c00" },
];
export const UNKNOWN_PART_COLOUR = "#b0b4ba";
const PART_COLOUR = new Map(PARTS.map((p) => [p.name, p.colour]));

export function partColour(part: string | null | undefined): string {
  return (part && PART_COLOUR.get(part)) ?? UNKNOWN_PART_COLOUR;
}

/** Joints with an IK handle, and how the page names them. */
export const HANDLES: { joint: JointName; label: string }[] = [
  { joint: "left_wrist", label: "L hand" },
  { joint: "right_wrist", label: "R hand" },
  { joint: "left_ankle", label: "L foot" },
  { joint: "right_ankle", label: "R foot" },
  { joint: "head", label: "Head" },
  { joint: "pelvis", label: "Hips" },
];
export const DEFAULT_PINS: JointName[] = ["left_ankle", "right_ankle"];

/** What a person calls the joint a body part turns about. */
export function jointLabel(joint: string): string {
  const names: Record<string, string> = {
    pelvis: "whole body (hips)",
    spine1: "lower back",
    spine2: "middle back",
    spine3: "upper back",
    neck: "neck",
    head: "head",
  };
  if (names[joint]) return names[joint];
  const [side, part] = joint.split("_");
  const parts: Record<string, string> = {
    hip: "thigh (hip)",
    knee: "shin (knee)",
    ankle: "foot (ankle)",
    foot: "toes",
    collar: "collarbone",
    shoulder: "upper arm (shoulder)",
    elbow: "forearm (elbow)",
    wrist: "hand (wrist)",
    hand: "fingers",
  };
  return `${side} ${parts[part] ?? part}`;
}

/** Shape fields of the pose JSON (snake_case, docs/body.md). */
export interface ShapeJson {
  stature: number;
  arm_length: number;
  leg_length: number;
  shoulder_width: number;
  hip_width: number;
  head_size: number;
  girth: number;
}

export const DEFAULT_SHAPE: ShapeJson = {
  stature: 1.75,
  arm_length: 1,
  leg_length: 1,
  shoulder_width: 1,
  hip_width: 1,
  head_size: 1,
  girth: 1,
};

export function shapeFromJson(json: unknown): ShapeJson {
  const shape = { ...DEFAULT_SHAPE };
  if (json && typeof json === "object") {
    for (const key of Object.keys(DEFAULT_SHAPE) as (keyof ShapeJson)[]) {
      const v = (json as Record<string, unknown>)[key];
      if (typeof v === "number" && Number.isFinite(v)) shape[key] = v;
    }
  }
  return shape;
}

/** The largest relative difference between two shapes' fields. */
export function shapeDifference(a: ShapeJson, b: ShapeJson): number {
  let d = 0;
  for (const key of Object.keys(DEFAULT_SHAPE) as (keyof ShapeJson)[]) {
    d = Math.max(d, Math.abs(a[key] - b[key]) / Math.abs(b[key] || 1));
  }
  return d;
}
