// Types of mannequin_kinematics.mjs: the body model and the IK solver in
// WebAssembly. Units: metres and radians; world frame +Y up, the figure
// faces +Z, its left is +X; quaternions [x, y, z, w]; image pixels, v down.

export type Vec3 = [number, number, number];
/** A joint by SMPL layout name ("left_wrist") or index (0..23). */
export type JointRef = string | number;

export interface BodyShape {
  /** metres, head top to floor; [1.40, 2.10] */
  stature: number;
  /** factors around the mean proportions */
  armLength: number; // [0.85, 1.15]
  legLength: number; // [0.85, 1.15]
  shoulderWidth: number; // [0.85, 1.20]
  hipWidth: number; // [0.85, 1.20]
  headSize: number; // [0.85, 1.25]
  girth: number; // [0.80, 1.40]
}

export interface Pose {
  /** 72 numbers: 24 joint-major axis-angle vectors (radians), joint 0 = global orientation */
  axisAngle: ArrayLike<number>;
  /** world position of the pelvis, metres */
  translation?: ArrayLike<number>;
}

export interface JointRange {
  /** false for the pelvis (global orientation) */
  limited: boolean;
  /** [min, max] radians; the swing lies in |f/F|^p + |a/A|^p <= 1 with F, A the bound of each quadrant */
  flexion: [number, number];
  abduction: [number, number];
  twist: [number, number];
  exponent: number;
}

export interface AnatomicalAngles {
  flexion: number;
  abduction: number;
  twist: number;
}

/** Orthographic / weak-perspective camera: u = u0 + s (R p).x, v = v0 - s (R p).y */
export interface ImageCamera {
  /** world -> camera rotation, row-major 3 x 3 (default identity) */
  rotation?: ArrayLike<number>;
  /** pixels per metre (default 1) */
  scale?: number;
  /** [u0, v0] pixels: where the world origin lands (default [0, 0]) */
  offset?: ArrayLike<number>;
}

/** A goal on one joint; `weight` (default 1) scales its squared residual. */
export type Goal =
  | { joint: JointRef; position: ArrayLike<number>; weight?: number }
  | { joint: JointRef; orientation: ArrayLike<number>; weight?: number }
  | { joint: JointRef; image: ArrayLike<number>; camera: ImageCamera; weight?: number };

/** A pin: the joint stays at `position` (default: where it is now). Give the
 * position taken at the start of a drag, so misses do not add up over frames. */
export type Pin = JointRef | { joint: JointRef; position?: ArrayLike<number>; weight?: number };

export interface SolveRequest {
  goals?: Goal[];
  pins?: Pin[];
  /** joints that may rotate: 24 booleans or a list of joints (default: all) */
  freeJoints?: boolean[] | JointRef[];
  /** may the root translate (default true) */
  freeTranslation?: boolean;
  /** the pose the regulariser pulls towards (default: the current pose) */
  reference?: Pose;
}

export interface SolveResult {
  /** per goal, in order: metres (position), radians (orientation) or pixels (image) */
  goalErrors: number[];
  /** per pin: how far it moved, metres */
  pinErrors: number[];
  iterations: number;
  /** every goal and pin within its tolerance */
  converged: boolean;
  /** the solver's objective at the result */
  cost: number;
}

/** kinematics::IkOptions (docs/kinematics.md) */
export interface IkOptions {
  maxIterations: number;
  positionTolerance: number; // metres
  orientationTolerance: number; // radians
  imageTolerance: number; // pixels
  regularization: number; // per radian^2
  translationRegularization: number; // per metre^2
  initialDamping: number;
  minDamping: number;
  maxDamping: number;
  maxStep: number; // radians (and metres) per iteration
  functionTolerance: number;
  /** extra starts when the goals are not met; 0 keeps a drag continuous */
  restarts: number;
  /** per joint, > 0: a stiffer joint takes a smaller share of the motion */
  jointStiffness: number[];
  translationStiffness: number;
}

/** setOptions also takes the stiffness of some joints by name. */
export type IkOptionsUpdate = Partial<Omit<IkOptions, "jointStiffness">> & {
  jointStiffness?: ArrayLike<number> | Record<string, number>;
};

export const DEFAULT_PIN_WEIGHT: number;

export class KinematicsError extends Error {}

export interface LoadOptions {
  /** the bytes of mannequin_kinematics_wasm.wasm (read from disk by default under Node) */
  wasmBinary?: ArrayBuffer | Uint8Array;
  /** where to fetch the .wasm from in the browser (emscripten's locateFile) */
  locateFile?: (path: string, prefix: string) => string;
}

export function loadKinematics(options?: LoadOptions): Promise<Kinematics>;

export class Kinematics {
  readonly jointNames: readonly string[];
  readonly jointParents: readonly number[];
  readonly mirroredJoints: readonly number[];
  readonly jointCount: number;
  jointIndex(joint: JointRef): number;
  jointRange(joint: JointRef): JointRange;
  /** unit axes in the parent frame */
  jointAxes(joint: JointRef): { flexion: Vec3; abduction: Vec3; twist: Vec3 };
  createMannequin(shape?: Partial<BodyShape>): Mannequin;
}

export class Mannequin {
  /** frees the wasm memory; the mannequin cannot be used afterwards */
  dispose(): void;
  readonly shape: BodyShape;
  setShape(shape: Partial<BodyShape>): void;
  pelvisHeight(): number;
  setPose(pose: Pose): void;
  getPose(): { axisAngle: Float64Array; translation: Vec3 };
  setTranslation(translation: ArrayLike<number>): void;
  /** 96 numbers: parent-relative quaternions [x, y, z, w] */
  localRotations(): Float64Array;
  /** 72 numbers: 24 x 3 world joint positions, metres */
  jointPositions(): Float64Array;
  jointPosition(joint: JointRef): Vec3;
  /** 96 numbers: world joint-frame quaternions [x, y, z, w] */
  jointRotations(): Float64Array;
  /** 72 numbers: T-pose joint positions, pelvis at the origin */
  restPositions(): Float64Array;
  withinLimits(tolerance?: number): boolean;
  clampToLimits(): void;
  anatomicalAngles(joint: JointRef): AnatomicalAngles;
  setAnatomicalAngles(joint: JointRef, angles: Partial<AnatomicalAngles>): void;
  rotateJoint(joint: JointRef, axis: ArrayLike<number>, angle: number, frame?: "world" | "parent" | "local"): void;
  mirror(): void;
  symmetrize(source?: "left" | "right"): void;
  resetToTPose(): void;
  resetJoint(joint: JointRef): void;
  resetSubtree(joint: JointRef): void;
  readonly options: IkOptions;
  setOptions(options: IkOptionsUpdate): void;
  solve(request: SolveRequest): SolveResult;
}
