// The mannequin's body model and IK solver in the browser and under Node:
// a typed wrapper over the WebAssembly module that scripts/build-wasm.sh
// builds next to this file (mannequin_kinematics_wasm.{mjs,wasm}).
// Types: mannequin_kinematics.d.ts; maths and units: docs/kinematics.md.
//
//   import { loadKinematics } from "./mannequin_kinematics.mjs";
//   const kin = await loadKinematics();
//   const m = kin.createMannequin({ stature: 1.8 });
//   m.setTranslation([0, m.pelvisHeight(), 0]);
//   const pins = ["left_ankle", "right_ankle"].map((j) => ({ joint: j, position: m.jointPosition(j) }));
//   const result = m.solve({ goals: [{ joint: "left_wrist", position: [0.3, 1.4, 0.4] }], pins });
//   m.jointPositions(); // Float64Array(72): 24 x 3 world positions, metres
//
// Conventions: metres and radians; world frame +Y up, the figure faces +Z,
// its left is +X; a pose is 24 SMPL axis-angle vectors (72 numbers, joint
// 0 = global orientation) plus the pelvis translation; quaternions are
// [x, y, z, w]; image goals are pixels with v pointing down.

import createMannequinKinematicsModule from "./mannequin_kinematics_wasm.mjs";

const GOAL_STRIDE = 20;
const OPTION_NAMES = [
  "maxIterations",
  "positionTolerance",
  "orientationTolerance",
  "imageTolerance",
  "regularization",
  "translationRegularization",
  "initialDamping",
  "minDamping",
  "maxDamping",
  "maxStep",
  "functionTolerance",
  "restarts",
];
const SHAPE_NAMES = [
  "stature",
  "armLength",
  "legLength",
  "shoulderWidth",
  "hipWidth",
  "headSize",
  "girth",
];
const FRAMES = { world: 0, parent: 1, local: 2 };
const GOAL_KINDS = { position: 0, orientation: 1, image: 2, pin: 3 };
/** Default weight of a pin (kinematics::kDefaultPinWeight). */
export const DEFAULT_PIN_WEIGHT = 1e4;

/** Thrown for bad input (unknown joint, wrong array length, invalid options). */
export class KinematicsError extends Error {
  constructor(message) {
    super(message);
    this.name = "KinematicsError";
  }
}

const isNode = typeof process === "object" && process.versions != null && process.versions.node != null;

/**
 * Loads the WebAssembly module. In the browser the .wasm file is fetched
 * next to mannequin_kinematics_wasm.mjs (bundlers such as Vite resolve it
 * through `new URL(..., import.meta.url)`); under Node it is read from disk.
 * @param {{ wasmBinary?: ArrayBuffer | Uint8Array, locateFile?: (path: string, prefix: string) => string }} [options]
 * @returns {Promise<Kinematics>}
 */
export async function loadKinematics(options = {}) {
  const moduleOptions = { ...options };
  if (isNode && !moduleOptions.wasmBinary) {
    const fsName = "node:fs/promises"; // a variable, so bundlers leave it alone
    const { readFile } = await import(/* @vite-ignore */ fsName);
    moduleOptions.wasmBinary = await readFile(new URL("./mannequin_kinematics_wasm.wasm", import.meta.url));
  }
  const wasm = await createMannequinKinematicsModule(moduleOptions);
  return new Kinematics(wasm);
}

/** The loaded module: the skeleton layout, joint limits, and mannequins. */
export class Kinematics {
  /** @param {any} wasm the emscripten module */
  constructor(wasm) {
    this._wasm = wasm;
    if (wasm._mk_abi_version() !== 1 || wasm._mk_goal_stride() !== GOAL_STRIDE) {
      throw new KinematicsError("mannequin_kinematics_wasm does not match this wrapper; rebuild it");
    }
    this._scratch = new Scratch(wasm);
    const count = wasm._mk_joint_count();
    /** @type {readonly string[]} joint names in layout order ("pelvis", "left_hip", ...) */
    this.jointNames = Object.freeze(Array.from({ length: count }, (_, j) => wasm.UTF8ToString(wasm._mk_joint_name(j))));
    /** @type {readonly number[]} parent of each joint, -1 for the pelvis */
    this.jointParents = Object.freeze(Array.from({ length: count }, (_, j) => wasm._mk_joint_parent(j)));
    /** @type {readonly number[]} the joint on the other side (centre joints: themselves) */
    this.mirroredJoints = Object.freeze(Array.from({ length: count }, (_, j) => wasm._mk_mirrored_joint(j)));
    this._index = new Map(this.jointNames.map((name, j) => [name, j]));
  }

  /** Number of joints (24). */
  get jointCount() {
    return this.jointNames.length;
  }

  /**
   * Index of a joint given by name or index.
   * @param {string | number} joint
   */
  jointIndex(joint) {
    if (typeof joint === "number") {
      if (Number.isInteger(joint) && joint >= 0 && joint < this.jointNames.length) return joint;
    } else if (this._index.has(joint)) {
      return this._index.get(joint);
    }
    throw new KinematicsError(`unknown joint ${JSON.stringify(joint)} (known: ${this.jointNames.join(", ")})`);
  }

  /**
   * A joint's anatomical range (radians): swing inside the superellipse
   * |f/F|^p + |a/A|^p <= 1 (F, A per quadrant), twist in [min, max].
   * @param {string | number} joint
   */
  jointRange(joint) {
    const j = this.jointIndex(joint);
    const v = this._scratch.call(8, (ptr) => this._wasm._mk_joint_range(j, ptr));
    return {
      limited: v[0] !== 0,
      flexion: [v[1], v[2]],
      abduction: [v[3], v[4]],
      twist: [v[5], v[6]],
      exponent: v[7],
    };
  }

  /**
   * The unit axes (parent frame) of a joint's flexion, abduction and twist.
   * @param {string | number} joint
   */
  jointAxes(joint) {
    const j = this.jointIndex(joint);
    const v = this._scratch.call(9, (ptr) => this._wasm._mk_joint_axes(j, ptr));
    return { flexion: [v[0], v[1], v[2]], abduction: [v[3], v[4], v[5]], twist: [v[6], v[7], v[8]] };
  }

  /**
   * A mannequin in the T-pose at the origin.
   * @param {Partial<import("./mannequin_kinematics.d.ts").BodyShape>} [shape]
   */
  createMannequin(shape = {}) {
    return new Mannequin(this, shape);
  }
}

// One growable buffer in the wasm heap for passing arrays. Every call
// re-reads HEAPF64, because a memory growth detaches the old view.
class Scratch {
  constructor(wasm) {
    this.wasm = wasm;
    this.capacity = 0;
    this.ptr = 0;
    this.ensure(1024);
  }
  ensure(doubles) {
    if (doubles <= this.capacity) return;
    if (this.ptr) this.wasm._free(this.ptr);
    this.capacity = Math.max(doubles, 2 * this.capacity);
    this.ptr = this.wasm._malloc(8 * this.capacity);
  }
  get heap() {
    return this.wasm.HEAPF64;
  }
  // Runs fn(ptr) on a zeroed buffer of `count` doubles and returns a copy.
  call(count, fn) {
    this.ensure(count);
    this.heap.fill(0, this.ptr / 8, this.ptr / 8 + count);
    this.check(fn(this.ptr));
    return this.heap.slice(this.ptr / 8, this.ptr / 8 + count);
  }
  check(status) {
    if (status === -1) throw new KinematicsError(this.wasm.UTF8ToString(this.wasm._mk_last_error()));
  }
}

function vector(values, length, what) {
  if (values == null || values.length !== length) {
    throw new KinematicsError(`${what} must be an array of ${length} numbers`);
  }
  for (let k = 0; k < length; k++) {
    if (typeof values[k] !== "number" || !Number.isFinite(values[k])) {
      throw new KinematicsError(`${what}[${k}] must be a finite number`);
    }
  }
  return values;
}

/** A posable mannequin: shape, pose, forward kinematics and the IK solver. */
export class Mannequin {
  constructor(kinematics, shape) {
    this._kin = kinematics;
    this._wasm = kinematics._wasm;
    this._scratch = kinematics._scratch;
    const values = this._shapeValues(shape, null);
    const s = this._scratch;
    s.ensure(7);
    s.heap.set(values, s.ptr / 8);
    this._ptr = this._wasm._mk_create(s.ptr);
    if (!this._ptr) throw new KinematicsError(this._wasm.UTF8ToString(this._wasm._mk_last_error()));
  }

  _live() {
    if (!this._ptr) throw new KinematicsError("this mannequin was disposed");
    return this._ptr;
  }

  _shapeValues(shape, current) {
    const base = current ?? [1.75, 1, 1, 1, 1, 1, 1];
    return SHAPE_NAMES.map((name, k) => {
      const v = shape[name];
      if (v === undefined) return base[k];
      if (typeof v !== "number" || !Number.isFinite(v)) throw new KinematicsError(`shape.${name} must be a finite number`);
      return v;
    });
  }

  /** Frees the wasm memory of this mannequin; it cannot be used afterwards. */
  dispose() {
    if (this._ptr) this._wasm._mk_destroy(this._ptr);
    this._ptr = 0;
  }

  /** The body shape (stature in metres; the other fields are factors). */
  get shape() {
    const v = this._scratch.call(7, (ptr) => this._wasm._mk_get_shape(this._live(), ptr));
    return Object.fromEntries(SHAPE_NAMES.map((name, k) => [name, v[k]]));
  }

  /** Changes (some of) the shape fields; the pose is kept. */
  setShape(shape) {
    const values = this._shapeValues(shape, Array.from(Object.values(this.shape)));
    const s = this._scratch;
    s.ensure(7);
    s.heap.set(values, s.ptr / 8);
    s.check(this._wasm._mk_set_shape(this._live(), s.ptr));
  }

  /** Height of the rest pelvis above the floor the feet stand on (metres). */
  pelvisHeight() {
    return this._wasm._mk_pelvis_height(this._live());
  }

  /**
   * Sets the pose (as given: see withinLimits / clampToLimits).
   * @param {{ axisAngle: ArrayLike<number>, translation?: ArrayLike<number> }} pose
   *   axisAngle: 72 numbers (24 axis-angle vectors, radians); translation: pelvis, metres
   */
  setPose({ axisAngle, translation = [0, 0, 0] }) {
    vector(axisAngle, 72, "axisAngle");
    vector(translation, 3, "translation");
    const s = this._scratch;
    s.ensure(75);
    s.heap.set(axisAngle, s.ptr / 8);
    s.heap.set(translation, s.ptr / 8 + 72);
    s.check(this._wasm._mk_set_pose(this._live(), s.ptr, s.ptr + 8 * 72));
  }

  /** The pose: 72 axis-angle numbers (angles in [0, pi]) and the translation. */
  getPose() {
    const v = this._scratch.call(75, (ptr) => this._wasm._mk_get_pose(this._live(), ptr, ptr + 8 * 72));
    return { axisAngle: v.slice(0, 72), translation: [v[72], v[73], v[74]] };
  }

  /** Moves the pelvis to a world position (metres), keeping the rotations. */
  setTranslation(translation) {
    const pose = this.getPose();
    this.setPose({ axisAngle: pose.axisAngle, translation });
  }

  /** Parent-relative joint rotations as quaternions: Float64Array(96), [x, y, z, w] per joint. */
  localRotations() {
    return this._scratch.call(96, (ptr) => this._wasm._mk_get_local_rotations(this._live(), ptr));
  }

  /** World joint positions of the current pose: Float64Array(72), 24 x 3, metres. */
  jointPositions() {
    return this._scratch.call(72, (ptr) => this._wasm._mk_joint_positions(this._live(), ptr));
  }

  /** World position of one joint, [x, y, z] metres. */
  jointPosition(joint) {
    const j = this._kin.jointIndex(joint);
    const p = this.jointPositions();
    return [p[3 * j], p[3 * j + 1], p[3 * j + 2]];
  }

  /** World rotations of the joints' frames: Float64Array(96), [x, y, z, w] per joint. */
  jointRotations() {
    return this._scratch.call(96, (ptr) => this._wasm._mk_joint_rotations(this._live(), ptr));
  }

  /** Rest (T-pose) joint positions, pelvis at the origin: Float64Array(72). */
  restPositions() {
    return this._scratch.call(72, (ptr) => this._wasm._mk_rest_positions(this._live(), ptr));
  }

  /** Is every joint within its limits (tolerance in radians)? */
  withinLimits(tolerance = 1e-6) {
    return this._wasm._mk_within_limits(this._live(), tolerance) === 1;
  }

  /** Moves every joint to the nearest rotation within its limits. */
  clampToLimits() {
    this._wasm._mk_clamp_to_limits(this._live());
  }

  /** A joint's rotation in anatomical terms (radians). */
  anatomicalAngles(joint) {
    const j = this._kin.jointIndex(joint);
    const v = this._scratch.call(3, (ptr) => this._wasm._mk_anatomical_angles(this._live(), j, ptr));
    return { flexion: v[0], abduction: v[1], twist: v[2] };
  }

  /** Sets a joint from anatomical angles (radians; missing ones 0), clamped into its range. */
  setAnatomicalAngles(joint, { flexion = 0, abduction = 0, twist = 0 }) {
    const j = this._kin.jointIndex(joint);
    this._scratch.check(this._wasm._mk_set_anatomical_angles(this._live(), j, flexion, abduction, twist));
  }

  /**
   * FK handle: turns a joint (and its subtree) about an axis through the
   * joint, then clamps it into its limits.
   * @param {string | number} joint
   * @param {ArrayLike<number>} axis 3 numbers (normalised here)
   * @param {number} angle radians
   * @param {"world" | "parent" | "local"} [frame] the frame `axis` is given in
   */
  rotateJoint(joint, axis, angle, frame = "world") {
    const j = this._kin.jointIndex(joint);
    vector(axis, 3, "axis");
    if (!(frame in FRAMES)) throw new KinematicsError(`frame must be "world", "parent" or "local"`);
    this._scratch.check(this._wasm._mk_rotate_joint(this._live(), j, axis[0], axis[1], axis[2], angle, FRAMES[frame]));
  }

  /** Reflects the pose left <-> right (x -> -x). */
  mirror() {
    this._wasm._mk_mirror(this._live());
  }

  /** Copies one side's rotations onto the other, mirrored. */
  symmetrize(source = "left") {
    if (source !== "left" && source !== "right") throw new KinematicsError(`source must be "left" or "right"`);
    this._scratch.check(this._wasm._mk_symmetrize(this._live(), source === "left" ? 1 : 2));
  }

  /** Every rotation back to the T-pose; the translation is kept. */
  resetToTPose() {
    this._wasm._mk_reset_to_t_pose(this._live());
  }

  /** One joint back to its rest rotation. */
  resetJoint(joint) {
    this._scratch.check(this._wasm._mk_reset_joint(this._live(), this._kin.jointIndex(joint)));
  }

  /** A joint and everything below it back to rest (e.g. a whole arm). */
  resetSubtree(joint) {
    this._scratch.check(this._wasm._mk_reset_subtree(this._live(), this._kin.jointIndex(joint)));
  }

  /** The solver options (kinematics::IkOptions, camelCase). */
  get options() {
    const v = this._scratch.call(OPTION_NAMES.length, (ptr) => this._wasm._mk_get_options(this._live(), ptr));
    const options = Object.fromEntries(OPTION_NAMES.map((name, k) => [name, v[k]]));
    const stiffness = this._scratch.call(25, (ptr) => this._wasm._mk_get_stiffness(this._live(), ptr));
    options.jointStiffness = Array.from(stiffness.subarray(0, 24));
    options.translationStiffness = stiffness[24];
    return options;
  }

  /**
   * Changes (some of) the solver options; throws on an invalid value.
   * jointStiffness: 24 numbers, or an object {jointName: stiffness} for some joints.
   */
  setOptions(options) {
    const known = [...OPTION_NAMES, "jointStiffness", "translationStiffness"];
    for (const name of Object.keys(options)) {
      if (!known.includes(name)) throw new KinematicsError(`unknown option ${name} (known: ${known.join(", ")})`);
    }
    const current = this.options;
    const values = OPTION_NAMES.map((name) => {
      const v = options[name] ?? current[name];
      if (typeof v !== "number" || !Number.isFinite(v)) throw new KinematicsError(`options.${name} must be a finite number`);
      return v;
    });
    const stiffness = [...current.jointStiffness, options.translationStiffness ?? current.translationStiffness];
    const given = options.jointStiffness;
    if (Array.isArray(given) || ArrayBuffer.isView(given)) {
      vector(given, 24, "options.jointStiffness").forEach((v, j) => (stiffness[j] = v));
    } else if (given) {
      for (const [joint, v] of Object.entries(given)) stiffness[this._kin.jointIndex(joint)] = v;
    }
    vector(stiffness, 25, "stiffness");
    const s = this._scratch;
    s.ensure(values.length + 25);
    s.heap.set(values, s.ptr / 8);
    s.heap.set(stiffness, s.ptr / 8 + values.length);
    s.check(this._wasm._mk_set_options(this._live(), s.ptr));
    s.check(this._wasm._mk_set_stiffness(this._live(), s.ptr + 8 * values.length));
  }

  /**
   * Solves IK from the current pose and makes the result the current pose
   * (always within the joint limits). The solver keeps its buffers across
   * calls: during a drag call solve() every frame with the same pins.
   * @param {import("./mannequin_kinematics.d.ts").SolveRequest} request
   * @returns {import("./mannequin_kinematics.d.ts").SolveResult}
   */
  solve({ goals = [], pins = [], freeJoints, freeTranslation = true, reference } = {}) {
    const ptr = this._live();
    const kin = this._kin;
    const records = [];
    for (const [i, goal] of goals.entries()) records.push(this._goalRecord(goal, `goals[${i}]`));
    let positions = null;
    for (const [i, pin] of pins.entries()) {
      const spec = typeof pin === "object" ? pin : { joint: pin };
      const j = kin.jointIndex(spec.joint);
      let position = spec.position;
      if (position === undefined) {
        positions ??= this.jointPositions();
        position = [positions[3 * j], positions[3 * j + 1], positions[3 * j + 2]];
      }
      vector(position, 3, `pins[${i}].position`);
      records.push([GOAL_KINDS.pin, j, spec.weight ?? DEFAULT_PIN_WEIGHT, ...position]);
    }
    const n = records.length;
    // Layout in the scratch buffer (doubles): goals | reference(75) | errors(n) | info(3) | flags(24 int32 = 12 doubles)
    const goalsAt = 0;
    const referenceAt = GOAL_STRIDE * n;
    const errorsAt = referenceAt + 75;
    const infoAt = errorsAt + n;
    const flagsAt = infoAt + 3;
    const s = this._scratch;
    s.ensure(flagsAt + 12);
    const base = s.ptr / 8;
    s.heap.fill(0, base, base + flagsAt + 12);
    records.forEach((record, i) => s.heap.set(record, base + goalsAt + GOAL_STRIDE * i));
    let referencePtr = 0;
    if (reference) {
      vector(reference.axisAngle, 72, "reference.axisAngle");
      vector(reference.translation ?? [0, 0, 0], 3, "reference.translation");
      s.heap.set(reference.axisAngle, base + referenceAt);
      s.heap.set(reference.translation ?? [0, 0, 0], base + referenceAt + 72);
      referencePtr = s.ptr + 8 * referenceAt;
    }
    let flagsPtr = 0;
    if (freeJoints) {
      const flags = new Int32Array(this._wasm.HEAPF64.buffer, s.ptr + 8 * flagsAt, 24);
      if (Array.isArray(freeJoints) && freeJoints.length === 24 && freeJoints.every((f) => typeof f === "boolean")) {
        freeJoints.forEach((f, j) => (flags[j] = f ? 1 : 0));
      } else {
        for (const joint of freeJoints) flags[kin.jointIndex(joint)] = 1;
      }
      flagsPtr = s.ptr + 8 * flagsAt;
    }
    s.check(
      this._wasm._mk_solve(ptr, s.ptr + 8 * goalsAt, n, flagsPtr, freeTranslation ? 1 : 0, referencePtr, s.ptr + 8 * errorsAt, s.ptr + 8 * infoAt),
    );
    const heap = s.heap;
    const errors = Array.from(heap.subarray(base + errorsAt, base + errorsAt + n));
    return {
      goalErrors: errors.slice(0, goals.length),
      pinErrors: errors.slice(goals.length),
      iterations: heap[base + infoAt],
      converged: heap[base + infoAt + 1] === 1,
      cost: heap[base + infoAt + 2],
    };
  }

  _goalRecord(goal, what) {
    const j = this._kin.jointIndex(goal.joint);
    const weight = goal.weight ?? 1;
    if (goal.position !== undefined) {
      return [GOAL_KINDS.position, j, weight, ...vector(goal.position, 3, `${what}.position`)];
    }
    if (goal.orientation !== undefined) {
      return [GOAL_KINDS.orientation, j, weight, ...vector(goal.orientation, 4, `${what}.orientation`)];
    }
    if (goal.image !== undefined) {
      const camera = goal.camera ?? {};
      const rotation = camera.rotation ?? [1, 0, 0, 0, 1, 0, 0, 0, 1];
      return [
        GOAL_KINDS.image,
        j,
        weight,
        ...vector(goal.image, 2, `${what}.image`),
        ...vector(rotation, 9, `${what}.camera.rotation`),
        camera.scale ?? 1,
        ...vector(camera.offset ?? [0, 0], 2, `${what}.camera.offset`),
      ];
    }
    throw new KinematicsError(`${what} needs a position, an orientation or an image point`);
  }
}
