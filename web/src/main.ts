// The page: wires the sketch canvas, the 3D viewer, the wasm kinematics and
// the server API around one undo history (state.ts). See docs/web.md.

import { ApiClient, ApiError, isAbort, ServerUnreachable, type ExportFormat, type InterpretResponse } from "./api";
import { DEFAULT_PINS, DEFAULT_SHAPE, HANDLES, PARTS, jointLabel, shapeDifference, type ShapeJson } from "./body";
import { PoseModel, type DragState } from "./kinematics";
import {
  isSessionJson,
  poseFromJson,
  poseToJson,
  readingFromResponse,
  sessionFromJson,
  sessionToJson,
  sketchOnPaper,
  sketchToJson,
  sketchToSvg,
  type SessionData,
} from "./session";
import { SketchCanvas, type Tool } from "./sketch";
import { INTERPRET_QUERY, Study, type StudyHookState } from "./study";
import {
  History,
  newSnapshotId,
  tPose,
  type AlternativePose,
  type PoseState,
  type Snapshot,
  type Stroke,
  type Vec3,
} from "./state";
import { byTestId, download, readFile, shrinkImage, toast, typingInto } from "./ui";
import { Viewer, type ViewName, type ViewerPose } from "./viewer";

const STORAGE_KEY = "mannequin.session.v1";
const REFERENCE_KEY = "mannequin.reference.v1";
/** the working state of a study task (study mode keeps the session above as it was) */
const STUDY_TASK_KEY = "mannequin.study.task.v1";
/** undo-history labels of sketch edits (the rest are pose edits), for the study's undo/redo events */
const SKETCH_LABELS = new Set(["stroke", "erase", "clear", "depth", "open"]);
const INTERPRET_DELAY_MS = 300;
const HEALTH_ONLINE_MS = 4000;
const HEALTH_OFFLINE_MS = 2000;

/** Read-only hooks for tests and the curious (docs/web.md). */
export interface TestHook {
  ready: boolean;
  meshReady: boolean;
  interpretCount: number;
  serverOnline: boolean;
  pose(): Record<string, unknown>;
  jointWorld(name: string): Vec3;
  tPoseJointWorld(name: string): Vec3;
  handleScreen(name: string): [number, number] | null;
  jointScreen(name: string): [number, number];
  sketchToClient(x: number, y: number): [number, number];
  withinLimits(tolerance?: number): boolean;
  lowestPoint(): number | null;
  strokeCount(): number;
  reading(): { parts: string[]; joints: Record<string, [number, number]> } | null;
  alternatives(): { description: string; score: number }[];
  history(): { index: number; length: number; label: string };
  selectedJoint(): string | null;
  gizmoAxis(): string | null;
  pins(): string[];
  lastError: string | null;
  /** study mode's state (study.ts), or null before the page is ready */
  study(): StudyHookState | null;
}

declare global {
  interface Window {
    __mannequin: TestHook;
  }
}

class App {
  private readonly api = new ApiClient();
  private model!: PoseModel;
  private viewer!: Viewer;
  private sketch!: SketchCanvas;
  private history!: History;
  private pins = new Set<string>(DEFAULT_PINS);
  private reference: { image: string; opacity: number } | null = null;
  private showReading = true;
  private wholeBody = false;
  private online = true;
  /** the server's request limit (/api/health): a larger photo is shrunk before it is sent */
  private maxUploadBytes = 8 << 20;
  private meshShape: ShapeJson | null = null;
  private meshLoading: Promise<void> | null = null;
  private meshFailed: ShapeJson | null = null;
  /** poses grounded on the stand-in figure's estimate, before the mesh was there */
  private readonly estimatedGround = new WeakSet<PoseState>();
  private nextStrokeId = 1;
  private interpretTimer = 0;
  private interpretController: AbortController | null = null;
  private healthTimer = 0;
  private saveTimer = 0;
  private drag: DragState | null = null;
  private rotateStart: PoseState | null = null;
  private statusKind: "idle" | "busy" | "error" | "offline" = "idle";
  // study mode (study.ts): what it locks, the shape it fixes, the session it put aside
  private study: Study | null = null;
  private locks = { sketch: false, pose: false, study: false };
  private lockedShape: ShapeJson | null = null;
  private stash: { history: History; pins: string[]; reference: { image: string; opacity: number } | null } | null =
    null;
  private storageKey = STORAGE_KEY;
  private lastTurn: { axis: Vec3; angle: number } | null = null;
  private viewTimer = 0;
  /** the interpreter's name from /api/health (recorded with the study's interpretations) */
  private serverModel: string | null = null;
  readonly hook: TestHook;

  constructor() {
    const app = this;
    this.hook = {
      ready: false,
      meshReady: false,
      interpretCount: 0,
      serverOnline: true,
      lastError: null,
      pose: () => poseToJson(app.history.current.pose, app.model.jointPositions()),
      jointWorld: (name) => app.model.jointWorld(name),
      tPoseJointWorld: (name) => app.tPoseJoint(name),
      handleScreen: (name) => app.viewer.handleClient(name),
      jointScreen: (name) => app.viewer.toClient(app.model.jointWorld(name)),
      sketchToClient: (x, y) => app.sketch.toClient([x, y]),
      withinLimits: (tolerance) => app.model.withinLimits(tolerance),
      lowestPoint: () => app.viewer.lowestPoint(),
      strokeCount: () => app.history.current.sketch.strokes.length,
      reading: () => {
        const r = app.history.current.reading;
        return r ? { parts: [...r.parts], joints: { ...r.joints } } : null;
      },
      alternatives: () => app.history.current.alternatives.map((a) => ({ description: a.description, score: a.score })),
      history: () => ({ ...app.history.position, label: app.history.current.label }),
      selectedJoint: () => app.viewer.selectedJoint,
      gizmoAxis: () => app.viewer.gizmoAxis,
      pins: () => [...app.pins],
      study: () => app.study?.hookState() ?? null,
    };
    window.__mannequin = this.hook;
  }

  async start(): Promise<void> {
    this.setStatus("Loading the kinematics…", "busy");
    try {
      this.model = await PoseModel.create(DEFAULT_SHAPE);
    } catch (error) {
      this.setStatus(`The kinematics module could not load: ${(error as Error).message}`, "error");
      throw error;
    }
    this.sketch = new SketchCanvas(
      byTestId("sketch-area"),
      byTestId<HTMLCanvasElement>("sketch-canvas"),
      byTestId("paper"),
      {
        onStroke: (stroke) => this.addStroke(stroke),
        onErase: (ids) => this.eraseStrokes(ids),
      },
    );
    this.viewer = new Viewer(byTestId("viewport"), {
      onHandleDragStart: (joint) => this.beginHandleDrag(joint),
      onHandleDrag: (joint, goal) => this.handleDrag(joint, goal),
      onHandleDragEnd: (joint, moved) => this.endHandleDrag(joint, moved),
      onHandleDoubleClick: (joint) => this.togglePin(joint),
      onSelect: (joint) => this.select(joint),
      onRotateStart: () => (this.rotateStart = this.model.read()),
      onRotate: (joint, axis, angle) => this.rotate(joint, axis, angle),
      onRotateEnd: (joint) => this.endRotate(joint),
    });

    const restored = this.restore();
    if (!restored) {
      const size = this.sketch.areaSize();
      this.history = new History(this.freshSnapshot(size.width, size.height));
    }
    this.bindUi();
    this.statusKind = "idle";
    this.show();
    this.viewer.setView("front");
    this.study = new Study({
      beginTask: (shape, resume) => this.beginStudyTask(shape, resume),
      endStudy: () => this.endStudy(),
      setLocks: (locks) => this.setLocks(locks),
      poseJson: () => this.currentPoseJson(),
      busy: () => this.viewer.dragging || this.sketch.drawing,
      hasReading: () => this.history.current.reading !== null,
    });
    void this.study.resume();
    this.hook.ready = true;
    this.ensureMesh();
    this.pollHealth();
    if (this.history.current.needsReading) this.scheduleInterpret(0);
  }

  // ---- state ------------------------------------------------------------

  private freshSnapshot(width: number, height: number, shape: ShapeJson = DEFAULT_SHAPE): Snapshot {
    return {
      id: newSnapshotId(),
      label: "start",
      sketch: { width, height, strokes: [] },
      pose: this.groundedTPose(shape),
      reading: null,
      alternatives: [],
      alternativeIndex: 0,
      needsReading: false,
    };
  }

  /** Shows the current state everywhere and saves it. */
  private show(): void {
    const state = this.history.current;
    this.model.apply(state.pose);
    this.viewer.setPose(this.viewerPose());
    this.sketch.show(state.sketch, state.reading);
    byTestId<HTMLButtonElement>("btn-undo").disabled = !this.history.canUndo;
    byTestId<HTMLButtonElement>("btn-redo").disabled = !this.history.canRedo;
    byTestId("sketch-hint").hidden = state.sketch.strokes.length > 0;
    this.renderAlternatives();
    if (this.statusKind !== "busy" && this.statusKind !== "offline") this.setIdleStatus();
    this.scheduleSave();
    this.ensureMesh();
  }

  private viewerPose(): ViewerPose {
    const t = this.model.read().translation;
    return {
      local: this.model.localRotations(),
      world: this.model.worldRotations(),
      positions: this.model.jointPositions(),
      restOffsets: this.model.restOffsets(),
      translation: t,
    };
  }

  /** `pose` moved so that the mannequin stands on the floor (x, z of the pelvis kept, or 0). */
  private ground(pose: PoseState, keepXZ: boolean): PoseState {
    const p: PoseState = {
      ...pose,
      translation: [keepXZ ? pose.translation[0] : 0, 0, keepXZ ? pose.translation[2] : 0],
    };
    this.model.apply(p);
    this.viewer.setPose(this.viewerPose());
    const lowest = this.viewer.lowestPoint() ?? this.model.lowestJointY() - 0.035;
    p.translation = [p.translation[0], -lowest, p.translation[2]];
    this.model.apply(p);
    if (!this.viewer.hasMesh) this.estimatedGround.add(p);
    return p;
  }

  private groundedTPose(shape: ShapeJson): PoseState {
    if (!this.viewer) return tPose(shape, 0.95);
    return this.ground(tPose(shape), false);
  }

  private tPoseJoint(name: string): Vec3 {
    const current = this.model.read();
    this.ground(tPose(current.shape), false);
    const p = this.model.jointWorld(name);
    this.model.apply(current);
    this.viewer.setPose(this.viewerPose());
    return p;
  }

  // ---- sketch edits -------------------------------------------------------

  private addStroke(stroke: Omit<Stroke, "id">): void {
    if (this.locks.sketch) return;
    const state = this.history.current;
    this.history.push({
      label: "stroke",
      sketch: { ...state.sketch, strokes: [...state.sketch.strokes, { ...stroke, id: this.nextStrokeId++ }] },
      needsReading: true,
    });
    this.show();
    this.scheduleInterpret();
    const t = stroke.t ?? [];
    this.record("stroke", {
      index: state.sketch.strokes.length,
      stroke: sketchToJson({ width: 0, height: 0, strokes: [{ ...stroke, id: 0 }] }).strokes[0],
      duration_ms: t.length ? Math.round(t[t.length - 1] * 1000) : 0,
      strokes: state.sketch.strokes.length + 1,
    });
  }

  private eraseStrokes(ids: number[]): void {
    if (this.locks.sketch) return;
    const state = this.history.current;
    const gone = new Set(ids);
    this.history.push({
      label: "erase",
      sketch: { ...state.sketch, strokes: state.sketch.strokes.filter((s) => !gone.has(s.id)) },
      needsReading: true,
    });
    this.show();
    this.scheduleInterpret();
    const indices = state.sketch.strokes.flatMap((s, i) => (gone.has(s.id) ? [i] : []));
    this.record("stroke_erase", {
      ...(indices.length ? { index: indices[0] } : {}),
      indices,
      strokes: this.history.current.sketch.strokes.length,
    });
  }

  private clearSketch(): void {
    const state = this.history.current;
    if (state.sketch.strokes.length === 0 || this.locks.sketch) return;
    const size = this.sketch.areaSize();
    this.cancelInterpret();
    this.history.push({
      label: "clear",
      sketch: { width: size.width, height: size.height, strokes: [] },
      reading: null,
      alternatives: [],
      alternativeIndex: 0,
      needsReading: false,
    });
    this.show();
    this.record("sketch_clear", { strokes: state.sketch.strokes.length });
  }

  private setTool(tool: Tool): void {
    this.sketch.setTool(tool);
    for (const b of document.querySelectorAll<HTMLButtonElement>("[data-tool]")) {
      const on = b.dataset.tool === tool;
      b.classList.toggle("active", on);
      b.setAttribute("aria-pressed", String(on));
    }
  }

  private undo(): void {
    if (this.viewer.dragging || this.sketch.drawing) return;
    const undone = this.history.current.label;
    if (!this.history.undo()) return;
    this.afterHistoryMove();
    this.recordHistoryMove("undo", undone);
  }

  private redo(): void {
    if (this.viewer.dragging || this.sketch.drawing) return;
    if (!this.history.redo()) return;
    this.afterHistoryMove();
    this.recordHistoryMove("redo", this.history.current.label);
  }

  /** An undo or redo for the study: of the sketch or of the pose (the step's label says which). */
  private recordHistoryMove(type: "undo" | "redo", label: string): void {
    this.record(type, {
      of: SKETCH_LABELS.has(label) ? "sketch" : "pose",
      label,
      strokes: this.history.current.sketch.strokes.length,
      pose: this.currentPoseJson(),
    });
  }

  private afterHistoryMove(): void {
    this.cancelInterpret();
    this.show();
    if (this.history.current.needsReading) this.scheduleInterpret();
  }

  // ---- interpretation ---------------------------------------------------

  private scheduleInterpret(delay = INTERPRET_DELAY_MS): void {
    clearTimeout(this.interpretTimer);
    this.interpretTimer = window.setTimeout(() => void this.interpret(), delay);
  }

  private cancelInterpret(): void {
    clearTimeout(this.interpretTimer);
    this.interpretController?.abort();
    this.interpretController = null;
    if (this.statusKind === "busy") this.statusKind = "idle";
  }

  private async interpret(): Promise<void> {
    const state = this.history.current;
    if (!state.needsReading) return;
    this.interpretController?.abort();
    if (state.sketch.strokes.length === 0) {
      this.history.amend({ reading: null, alternatives: [], alternativeIndex: 0, needsReading: false });
      this.show();
      return;
    }
    if (!this.online) {
      this.setStatus("The server cannot be reached: the sketch will be read when it is back.", "offline");
      return;
    }
    const controller = new AbortController();
    this.interpretController = controller;
    const requested = state.id;
    const strokeIds = state.sketch.strokes.map((s) => s.id);
    this.setStatus("Reading the sketch…", "busy");
    const t0 = performance.now();
    const sent = sketchToJson(state.sketch);
    let response: InterpretResponse;
    try {
      response = await this.api.interpret(sent, controller.signal);
    } catch (error) {
      if (isAbort(error)) return;
      if (this.interpretController === controller) this.interpretController = null;
      if (error instanceof ServerUnreachable) {
        this.setOnline(false);
        this.setStatus("The server cannot be reached: the sketch will be read when it is back.", "offline");
      } else {
        const message = error instanceof ApiError ? error.message : String(error);
        this.hook.lastError = message;
        this.setStatus(`The sketch could not be read: ${message}`, "error");
      }
      return;
    }
    if (this.interpretController === controller) this.interpretController = null;
    if (this.history.current.id !== requested || this.viewer.dragging) {
      // The page moved on while the answer was on its way.
      if (this.statusKind === "busy") this.statusKind = "idle";
      return;
    }
    const ms = response.timing_ms?.total ?? performance.now() - t0;
    let pose: PoseState;
    let alternatives: AlternativePose[];
    try {
      const read = poseFromJson(response);
      // Study mode keeps the study's body shape: the reference's.
      if (this.lockedShape) read.shape = { ...this.lockedShape };
      pose = this.ground({ ...read, translation: [0, 0, 0] }, false);
      alternatives = [
        { description: "As read", score: 1, pose },
        ...(response.alternatives ?? []).map((a) => ({
          description: a.description,
          score: a.score,
          pose: this.ground({ ...poseFromJson(a, read.shape), shape: read.shape, translation: [0, 0, 0] }, false),
        })),
      ];
    } catch (error) {
      this.setStatus(`The server's answer could not be used: ${(error as Error).message}`, "error");
      return;
    }
    this.history.amend({
      pose,
      reading: readingFromResponse(response, strokeIds, ms),
      alternatives: alternatives.length > 1 ? alternatives : [],
      alternativeIndex: 0,
      needsReading: false,
    });
    this.statusKind = "idle";
    this.hook.interpretCount++;
    this.show();
    this.viewer.refit();
    this.record("interpret", {
      sketch: sent,
      query: INTERPRET_QUERY,
      ...(this.serverModel ? { model: this.serverModel } : {}),
      result: response,
      strokes: strokeIds.length,
      ms: Math.round(ms * 10) / 10,
      pose: this.currentPoseJson(),
    });
  }

  private renderAlternatives(): void {
    const state = this.history.current;
    const box = byTestId("alternatives");
    const list = byTestId("alternatives-list");
    list.replaceChildren();
    box.hidden = state.alternatives.length < 2;
    state.alternatives.forEach((alt, i) => {
      const b = document.createElement("button");
      b.type = "button";
      b.className = "small";
      b.dataset.testid = `alternative-${i}`;
      b.setAttribute("aria-pressed", String(i === state.alternativeIndex));
      b.textContent = alt.description;
      if (i > 0) {
        const score = document.createElement("span");
        score.className = "score";
        score.textContent = ` ${Math.round(alt.score * 100)}%`;
        b.append(score);
      }
      b.title =
        i === 0
          ? "The pose as the interpreter read it"
          : `Another depth reading (plausibility ${Math.round(alt.score * 100)}%)`;
      b.addEventListener("click", () => this.chooseAlternative(i));
      list.append(b);
    });
  }

  private chooseAlternative(i: number): void {
    const state = this.history.current;
    const alt = state.alternatives[i];
    if (!alt || i === state.alternativeIndex) return;
    this.history.push({ label: "depth", pose: alt.pose, alternativeIndex: i, needsReading: false });
    this.show();
    this.viewer.refit();
    this.record("alternative", {
      index: i,
      description: alt.description,
      score: alt.score,
      pose: this.currentPoseJson(),
    });
  }

  // ---- 3D edits ---------------------------------------------------------

  private beginHandleDrag(joint: string): void {
    if (this.locks.pose) return;
    this.model.apply(this.history.current.pose);
    this.drag = this.model.beginDrag(joint, [...this.pins], this.wholeBody);
    byTestId("view-hint").hidden = true;
  }

  private handleDrag(joint: string, goal: Vec3): void {
    if (!this.drag || this.drag.joint !== joint) return;
    this.model.dragTo(this.drag, goal);
    this.viewer.setPose(this.viewerPose());
  }

  private endHandleDrag(joint: string, moved: boolean): void {
    const drag = this.drag;
    this.drag = null;
    if (!drag || !moved || !drag.result) return;
    this.history.push({ label: `move ${joint}`, pose: this.model.read(), alternativeIndex: -1, needsReading: false });
    this.show();
    this.record("ik", {
      joint,
      whole_body: this.wholeBody,
      pins: drag.pins.map((p) => p.joint),
      pose: this.currentPoseJson(),
    });
  }

  private select(joint: string | null): void {
    if (joint && this.locks.pose) joint = null;
    this.viewer.select(joint);
    const label = byTestId("selection");
    label.hidden = !joint;
    if (joint) label.textContent = `Turning the ${jointLabel(joint)} — drag a ring; Esc to put away`;
  }

  private rotate(joint: string, axis: Vec3, angle: number): void {
    if (!this.rotateStart) return;
    this.lastTurn = { axis, angle };
    this.model.rotateFrom(this.rotateStart, joint, axis, angle);
    this.viewer.setPose(this.viewerPose());
  }

  private endRotate(joint: string): void {
    const start = this.rotateStart;
    this.rotateStart = null;
    if (!start) return;
    const pose = this.model.read();
    const changed = pose.axisAngle.some((v, i) => Math.abs(v - start.axisAngle[i]) > 1e-9);
    if (!changed) return;
    this.history.push({ label: "turn", pose: this.ground(pose, true), alternativeIndex: -1, needsReading: false });
    this.show();
    const turn = this.lastTurn;
    this.record("fk", {
      joint,
      ...(turn ? { axis: turn.axis, angle_deg: Math.round(((turn.angle * 180) / Math.PI) * 100) / 100 } : {}),
      pose: this.currentPoseJson(),
    });
  }

  private mirror(): void {
    if (this.locks.pose) return;
    this.model.apply(this.history.current.pose);
    this.model.mirror();
    this.history.push({
      label: "mirror",
      pose: this.ground(this.model.read(), true),
      alternativeIndex: -1,
      needsReading: false,
    });
    this.show();
    this.viewer.refit();
    // Mirror turns every joint: an FK edit about the whole body.
    this.record("fk", { joint: "pelvis", op: "mirror", pose: this.currentPoseJson() });
  }

  private resetPose(): void {
    if (this.locks.pose) return;
    this.history.push({
      label: "T-pose",
      pose: this.ground(tPose(this.history.current.pose.shape), false),
      alternativeIndex: -1,
      needsReading: false,
    });
    this.show();
    this.viewer.refit();
    this.record("pose_reset", { pose: this.currentPoseJson() });
  }

  private togglePin(joint: string): void {
    if (this.pins.has(joint)) this.pins.delete(joint);
    else this.pins.add(joint);
    this.renderPins();
    this.scheduleSave();
  }

  private renderPins(): void {
    this.viewer.setPins(this.pins);
    for (const b of byTestId("pins").querySelectorAll<HTMLButtonElement>("button")) {
      const on = this.pins.has(b.dataset.joint!);
      b.classList.toggle("pinned", on);
      b.setAttribute("aria-pressed", String(on));
      b.title = `${on ? "Pinned" : "Free"}: click to ${on ? "free" : "pin"} (also double-click the handle)`;
    }
  }

  // ---- study mode (study.ts drives it) ---------------------------------

  private record(type: string, data: Record<string, unknown> = {}): void {
    this.study?.record(type, data);
  }

  /** The pose JSON of the current state (world frame, with the joints). */
  private currentPoseJson(): Record<string, unknown> {
    const pose = this.history.current.pose;
    this.model.apply(pose);
    return poseToJson(pose, this.model.jointPositions());
  }

  private cameraJson(): { camera: number[]; target: number[] } {
    const r = (v: number) => Math.round(v * 1e4) / 1e4;
    const c = this.viewer.camera.position;
    const t = this.viewer.controls.target;
    return { camera: [r(c.x), r(c.y), r(c.z)], target: [r(t.x), r(t.y), r(t.z)] };
  }

  /** A view chosen with the buttons or keys (recorded for the study). */
  private setView(view: ViewName): void {
    this.viewer.setView(view);
    this.record("view", { view, ...this.cameraJson() });
  }

  /** A study task's fresh state (the T-pose of the study's shape), the page's session put aside. */
  private beginStudyTask(shape: ShapeJson, resume: boolean): void {
    if (!this.stash) {
      this.persist();
      this.stash = { history: this.history, pins: [...this.pins], reference: this.reference };
    }
    this.cancelInterpret();
    this.select(null);
    if (!this.serverModel) void this.checkHealth();
    this.storageKey = STUDY_TASK_KEY;
    this.lockedShape = { ...shape };
    let restored: Snapshot | null = null;
    if (resume) {
      try {
        const data = sessionFromJson(
          JSON.parse(localStorage.getItem(STUDY_TASK_KEY) ?? "null"),
          () => this.nextStrokeId++,
        );
        restored = {
          id: newSnapshotId(),
          label: "restored",
          sketch: data.sketch,
          pose: { ...data.pose, shape: { ...shape } },
          reading: data.reading,
          alternatives: data.alternatives,
          alternativeIndex: data.alternativeIndex,
          needsReading: data.reading === null && data.sketch.strokes.length > 0,
        };
      } catch {
        restored = null;
      }
    }
    const size = this.sketch.areaSize();
    this.history = new History(restored ?? this.freshSnapshot(size.width, size.height, shape));
    this.pins = new Set(restored ? this.pins : DEFAULT_PINS);
    this.renderPins();
    this.setReference(null);
    this.show();
    this.viewer.setView("front");
    if (this.history.current.needsReading) this.scheduleInterpret(0);
  }

  /** Study mode is over: back to the page's own session. */
  private endStudy(): void {
    this.cancelInterpret();
    this.select(null);
    localStorage.removeItem(STUDY_TASK_KEY);
    this.storageKey = STORAGE_KEY;
    this.lockedShape = null;
    this.setLocks({ sketch: false, pose: false, study: false });
    const stash = this.stash;
    this.stash = null;
    if (stash) {
      this.history = stash.history;
      this.pins = new Set(stash.pins);
      this.renderPins();
      this.setReference(stash.reference);
    }
    this.show();
    this.viewer.setView("front");
  }

  private setLocks(locks: { sketch: boolean; pose: boolean; study: boolean }): void {
    this.locks = { ...locks };
    const disable = (id: string, off: boolean) => (byTestId<HTMLButtonElement>(id).disabled = off);
    for (const id of ["btn-pen", "btn-eraser", "btn-clear"]) disable(id, locks.sketch);
    for (const id of ["btn-mirror", "btn-reset"]) disable(id, locks.pose);
    for (const id of ["btn-load", "btn-reference", "btn-study"]) disable(id, locks.study);
    byTestId("alternatives").classList.toggle("locked", locks.sketch);
    if (locks.pose) this.select(null);
    document.body.classList.toggle("studying", locks.study);
    if (this.statusKind === "idle") this.setIdleStatus();
  }

  // ---- the mannequin mesh ---------------------------------------------

  /** Fetches the wooden mannequin for the current shape (a rest pose through /api/export). */
  private ensureMesh(): void {
    if (this.meshLoading || !this.online) return;
    const shape = this.history.current.pose.shape;
    if (this.meshShape && shapeDifference(shape, this.meshShape) < 0.01) return;
    if (this.meshFailed && shapeDifference(shape, this.meshFailed) < 0.01) return;
    const first = !this.viewer.hasMesh;
    this.meshLoading = (async () => {
      try {
        const rest = poseToJson(tPose(shape, 1));
        const blob = await this.api.exportPose(rest, "glb");
        await this.viewer.setMesh(await blob.arrayBuffer());
        this.meshShape = { ...shape };
        this.hook.meshReady = true;
        if (first) {
          // The stand-in's grounding was an estimate: put the mesh's lowest point on the floor.
          const state = this.history.current;
          if (this.estimatedGround.has(state.pose)) this.history.amend({ pose: this.ground(state.pose, true) });
        }
      } catch (error) {
        if (error instanceof ServerUnreachable) {
          this.setOnline(false);
        } else {
          this.meshFailed = { ...shape };
          toast(`The mannequin mesh could not load: ${(error as Error).message}`, "error");
        }
      } finally {
        this.meshLoading = null;
      }
      this.show();
    })();
  }

  // ---- server health --------------------------------------------------

  private pollHealth(): void {
    clearTimeout(this.healthTimer);
    this.healthTimer = window.setTimeout(
      () => void this.checkHealth(),
      this.online ? HEALTH_ONLINE_MS : HEALTH_OFFLINE_MS,
    );
  }

  private async checkHealth(): Promise<boolean> {
    clearTimeout(this.healthTimer);
    let ok = true;
    try {
      const health = await this.api.health(AbortSignal.timeout(5000));
      if (typeof health.model === "string") this.serverModel = health.model;
      const limit = Number(health.limits?.max_body_bytes);
      if (Number.isFinite(limit) && limit > 0) this.maxUploadBytes = limit;
    } catch (error) {
      // Refused or dropped connections mean the server is gone; a slow
      // answer (a timeout) only that it is busy.
      if (error instanceof ServerUnreachable) ok = false;
      else if ((error as Error).name === "TimeoutError" || isAbort(error)) ok = this.online;
    }
    this.setOnline(ok);
    this.pollHealth();
    return ok;
  }

  private setOnline(online: boolean): void {
    const was = this.online;
    this.online = online;
    this.hook.serverOnline = online;
    byTestId("server-banner").hidden = online;
    byTestId("server-banner-state").textContent = online ? "" : "Retrying…";
    if (online && !was) {
      if (this.statusKind === "offline") this.statusKind = "idle";
      toast("The server is back.");
      this.show();
      if (this.history.current.needsReading) this.scheduleInterpret(0);
    }
    if (!online && was) this.pollHealth();
  }

  // ---- files ------------------------------------------------------------

  private async exportFromServer(format: ExportFormat): Promise<void> {
    const pose = poseToJson(this.history.current.pose, this.model.jointPositions());
    try {
      const blob = await this.api.exportPose(pose, format);
      download(blob, `mannequin.${format}`);
      toast(`Saved mannequin.${format}`);
    } catch (error) {
      if (error instanceof ServerUnreachable) {
        this.setOnline(false);
        toast(`The server cannot be reached, so ${format.toUpperCase()} export has to wait.`, "error");
      } else {
        toast(`Export failed: ${(error as Error).message}`, "error");
      }
    }
  }

  private async exportPng(): Promise<void> {
    download(await this.viewer.screenshot(), "mannequin-view.png");
  }

  private exportSvg(): void {
    const state = this.history.current;
    download(new Blob([sketchToSvg(state.sketch, state.reading)], { type: "image/svg+xml" }), "sketch.svg");
  }

  private sessionData(): SessionData {
    const s = this.history.current;
    return {
      sketch: s.sketch,
      pose: s.pose,
      reading: s.reading,
      alternatives: s.alternatives,
      alternativeIndex: s.alternativeIndex,
      pins: [...this.pins],
      reference: this.reference,
    };
  }

  private saveSession(): void {
    const json = sessionToJson(this.sessionData(), this.model.jointPositions());
    download(new Blob([JSON.stringify(json, null, 1)], { type: "application/json" }), "mannequin-session.json");
  }

  /** A file from Open or dropped on the sketch: a saved session, else a drawing to read. */
  private async openFile(file: File): Promise<void> {
    if (this.locks.study) return;
    if (/\.json$/i.test(file.name) || file.type === "application/json") {
      let json: unknown = null;
      try {
        json = JSON.parse(await readFile(file, "text"));
      } catch {
        // not JSON: the server says what is wrong with it
      }
      if (isSessionJson(json)) return this.loadSession(file, json);
    }
    await this.openDrawing(file);
  }

  private loadSession(file: File, json: unknown): void {
    try {
      const data = sessionFromJson(json, () => this.nextStrokeId++);
      this.cancelInterpret();
      this.history.push({
        label: "open",
        sketch: data.sketch,
        pose: data.pose,
        reading: data.reading,
        alternatives: data.alternatives,
        alternativeIndex: data.alternativeIndex,
        needsReading: false,
      });
      this.pins = new Set(data.pins);
      this.renderPins();
      this.setReference(data.reference);
      this.select(null);
      this.show();
      this.viewer.refit();
      toast(`Opened ${file.name}`);
    } catch (error) {
      toast(`${file.name} could not be opened: ${(error as Error).message}`, "error", 6000);
    }
  }

  /**
   * A drawing file (a scan or photo of a pen sketch, an SVG, a sketch JSON)
   * read into strokes by the server, then interpreted like drawn strokes. An
   * image stays under the strokes as the reference, to check the tracing
   * against. Undo brings back the sketch it replaced.
   */
  private async openDrawing(file: File): Promise<void> {
    const isImage = ["image/png", "image/jpeg"].includes(file.type) || /\.(png|jpe?g)$/i.test(file.name);
    this.setStatus(`Reading ${file.name}…`, "busy");
    try {
      const body = file.size > this.maxUploadBytes && isImage ? await shrinkImage(file, this.maxUploadBytes) : file;
      const drawing = await this.api.trace(body);
      const sketch = sketchOnPaper(drawing, this.sketch.areaSize(), () => this.nextStrokeId++);
      const reference = isImage ? await readFile(file, "dataURL") : null;
      this.cancelInterpret();
      this.history.push({
        label: "open drawing",
        sketch,
        reading: null,
        alternatives: [],
        alternativeIndex: 0,
        needsReading: true,
      });
      if (reference) this.setReference({ image: reference, opacity: 0.4 });
      this.select(null);
      this.show();
      this.scheduleInterpret(0);
      toast(`Opened ${file.name}: ${sketch.strokes.length} strokes`);
    } catch (error) {
      this.setIdleStatus();
      toast(`${file.name} could not be read: ${(error as Error).message}`, "error", 6000);
    }
  }

  private scheduleSave(): void {
    clearTimeout(this.saveTimer);
    this.saveTimer = window.setTimeout(() => this.persist(), 300);
  }

  /** The current session into localStorage (the reference image apart: it may be big). */
  private persist(): void {
    try {
      const json = sessionToJson({ ...this.sessionData(), reference: null });
      localStorage.setItem(this.storageKey, JSON.stringify(json));
    } catch {
      // storage full or disabled: the session lives on in the page
    }
    if (this.storageKey !== STORAGE_KEY) return;
    try {
      if (this.reference) localStorage.setItem(REFERENCE_KEY, JSON.stringify(this.reference));
      else localStorage.removeItem(REFERENCE_KEY);
    } catch {
      localStorage.removeItem(REFERENCE_KEY);
    }
  }

  private restore(): boolean {
    try {
      const text = localStorage.getItem(STORAGE_KEY);
      if (!text) return false;
      const data = sessionFromJson(JSON.parse(text), () => this.nextStrokeId++);
      this.history = new History({
        id: newSnapshotId(),
        label: "restored",
        sketch: data.sketch,
        pose: data.pose,
        reading: data.reading,
        alternatives: data.alternatives,
        alternativeIndex: data.alternativeIndex,
        needsReading: data.reading === null && data.sketch.strokes.length > 0,
      });
      this.pins = new Set(data.pins);
      const ref = localStorage.getItem(REFERENCE_KEY);
      if (ref) this.setReference(JSON.parse(ref));
      return true;
    } catch {
      localStorage.removeItem(STORAGE_KEY);
      return false;
    }
  }

  private setReference(reference: { image: string; opacity: number } | null): void {
    this.reference = reference;
    const img = byTestId<HTMLImageElement>("reference-image");
    byTestId("reference-controls").hidden = !reference;
    if (reference) {
      img.src = reference.image;
      img.style.opacity = String(reference.opacity);
      img.hidden = false;
      byTestId<HTMLInputElement>("reference-opacity").value = String(reference.opacity);
    } else {
      img.removeAttribute("src");
      img.hidden = true;
    }
    this.scheduleSave();
  }

  // ---- status -----------------------------------------------------------

  private setStatus(text: string, kind: "idle" | "busy" | "error" | "offline"): void {
    this.statusKind = kind;
    const el = byTestId("status");
    el.textContent = text;
    el.classList.toggle("busy", kind === "busy");
    el.classList.toggle("error", kind === "error" || kind === "offline");
  }

  private setIdleStatus(): void {
    const state = this.history.current;
    const n = state.sketch.strokes.length;
    if (this.locks.study && this.locks.sketch && !this.locks.pose) {
      this.setStatus("Study task: pose the mannequin with the 3D tools.", "idle");
    } else if (n === 0) {
      this.setStatus("Draw a figure to start; the mannequin follows after each stroke.", "idle");
    } else if (state.reading) {
      const alts = state.alternatives.length - 1;
      const read = state.reading.strokeIds.length;
      const unknown = state.reading.parts.filter((p) => p === "unknown").length;
      let text = `Read ${read} stroke${read === 1 ? "" : "s"} in ${Math.round(state.reading.ms)} ms`;
      if (unknown > 0) text += ` (${unknown} not recognised, in grey)`;
      if (alts > 0) text += ` — ${alts} other depth reading${alts === 1 ? "" : "s"} below the 3D view`;
      this.setStatus(text, "idle");
    } else {
      this.setStatus(`${n} stroke${n === 1 ? "" : "s"}`, "idle");
    }
  }

  // ---- UI wiring --------------------------------------------------------

  private bindUi(): void {
    const on = (id: string, handler: () => void) => byTestId(id).addEventListener("click", handler);
    on("btn-pen", () => this.setTool("pen"));
    on("btn-eraser", () => this.setTool("eraser"));
    on("btn-undo", () => this.undo());
    on("btn-redo", () => this.redo());
    on("btn-clear", () => this.clearSketch());
    on("btn-mirror", () => this.mirror());
    on("btn-reset", () => this.resetPose());
    on("btn-view-front", () => this.setView("front"));
    on("btn-view-side", () => this.setView("side"));
    on("btn-view-top", () => this.setView("top"));
    // Orbit, zoom and pan for the study: one view event when the camera comes to rest.
    this.viewer.controls.addEventListener("end", () => {
      clearTimeout(this.viewTimer);
      this.viewTimer = window.setTimeout(() => this.record("view", { view: "orbit", ...this.cameraJson() }), 400);
    });
    on("btn-retry", () => {
      byTestId("server-banner-state").textContent = "Checking…";
      void this.checkHealth().then((ok) => {
        if (!ok) byTestId("server-banner-state").textContent = "Still not reachable; retrying…";
      });
    });

    // export menu
    const menuButton = byTestId("btn-export");
    const menu = byTestId("export-menu");
    const setMenu = (open: boolean) => {
      menu.hidden = !open;
      menuButton.setAttribute("aria-expanded", String(open));
    };
    menuButton.addEventListener("click", (e) => {
      e.stopPropagation();
      setMenu(menu.hidden);
    });
    document.addEventListener("pointerdown", (e) => {
      if (!menu.hidden && !(e.target as HTMLElement).closest(".menu")) setMenu(false);
    });
    const item = (id: string, action: () => void | Promise<void>) =>
      on(id, () => {
        setMenu(false);
        void action();
      });
    item("btn-export-glb", () => this.exportFromServer("glb"));
    item("btn-export-bvh", () => this.exportFromServer("bvh"));
    item("btn-export-json", () => this.exportFromServer("json"));
    item("btn-export-png", () => this.exportPng());
    item("btn-export-svg", () => this.exportSvg());

    // session files
    const sessionInput = byTestId<HTMLInputElement>("input-session");
    on("btn-save", () => this.saveSession());
    on("btn-load", () => sessionInput.click());
    sessionInput.addEventListener("change", () => {
      const file = sessionInput.files?.[0];
      sessionInput.value = "";
      if (file) void this.openFile(file);
    });
    // a session or a drawing dropped on the sketch opens as Open does
    const area = byTestId("sketch-area");
    area.addEventListener("dragover", (e) => {
      if (!e.dataTransfer?.types.includes("Files") || this.locks.study) return;
      e.preventDefault();
      e.dataTransfer.dropEffect = "copy";
    });
    area.addEventListener("drop", (e) => {
      const file = e.dataTransfer?.files[0];
      if (!file) return;
      e.preventDefault();
      void this.openFile(file);
    });

    // reference image
    const refInput = byTestId<HTMLInputElement>("input-reference");
    on("btn-reference", () => refInput.click());
    refInput.addEventListener("change", async () => {
      const file = refInput.files?.[0];
      refInput.value = "";
      if (!file) return;
      try {
        this.setReference({
          image: await readFile(file, "dataURL"),
          opacity: Number(byTestId<HTMLInputElement>("reference-opacity").value),
        });
      } catch (error) {
        toast(`The image could not be read: ${(error as Error).message}`, "error");
      }
    });
    byTestId<HTMLInputElement>("reference-opacity").addEventListener("input", (e) => {
      if (!this.reference) return;
      this.reference = { ...this.reference, opacity: Number((e.target as HTMLInputElement).value) };
      byTestId<HTMLImageElement>("reference-image").style.opacity = String(this.reference.opacity);
      this.scheduleSave();
    });
    on("btn-reference-remove", () => this.setReference(null));

    // reading overlay
    const readingToggle = byTestId<HTMLInputElement>("toggle-reading");
    readingToggle.addEventListener("change", () => {
      this.showReading = readingToggle.checked;
      this.sketch.setShowReading(this.showReading);
    });

    const wholeBody = byTestId<HTMLInputElement>("toggle-whole-body");
    wholeBody.addEventListener("change", () => (this.wholeBody = wholeBody.checked));

    // pins
    const pins = byTestId("pins");
    for (const { joint, label } of HANDLES) {
      const b = document.createElement("button");
      b.type = "button";
      b.className = "small";
      b.dataset.joint = joint;
      b.dataset.testid = `pin-${joint}`;
      b.textContent = label;
      b.addEventListener("click", () => this.togglePin(joint));
      pins.append(b);
    }
    this.renderPins();

    // help
    const help = byTestId("help-panel");
    const legend = byTestId("legend");
    for (const part of PARTS) {
      const s = document.createElement("span");
      s.style.setProperty("--swatch", part.colour);
      s.textContent = part.label;
      legend.append(s);
    }
    const setHelp = (open: boolean) => (help.hidden = !open);
    on("btn-help", () => setHelp(help.hidden));
    on("btn-help-close", () => setHelp(false));
    help.addEventListener("click", (e) => {
      if (e.target === help) setHelp(false);
    });

    window.addEventListener("keydown", (e) => this.onKey(e, setHelp, setMenu));
  }

  private onKey(e: KeyboardEvent, setHelp: (open: boolean) => void, setMenu: (open: boolean) => void): void {
    if (typingInto(e.target)) return;
    const mod = e.ctrlKey || e.metaKey;
    const key = e.key.toLowerCase();
    const help = byTestId("help-panel");
    if (mod && key === "z") {
      e.preventDefault();
      if (e.shiftKey) this.redo();
      else this.undo();
    } else if (mod && key === "y") {
      e.preventDefault();
      this.redo();
    } else if (mod && key === "s") {
      e.preventDefault();
      this.saveSession();
    } else if (mod && key === "o") {
      e.preventDefault();
      if (!this.locks.study) byTestId<HTMLInputElement>("input-session").click();
    } else if (mod || e.altKey) {
      return;
    } else if (key === "escape") {
      if (!help.hidden) setHelp(false);
      else this.select(null);
      setMenu(false);
    } else if (e.key === "?" || key === "f1") {
      e.preventDefault();
      setHelp(help.hidden);
    } else if (!help.hidden) {
      return;
    } else if (!byTestId("study-panel").hidden) {
      return;
    } else if (key === "p") {
      this.setTool("pen");
    } else if (key === "e") {
      this.setTool("eraser");
    } else if (key === "delete" && e.shiftKey) {
      this.clearSketch();
    } else if (key === "m") {
      this.mirror();
    } else if (key === "t") {
      this.resetPose();
    } else if (key === "o") {
      const toggle = byTestId<HTMLInputElement>("toggle-reading");
      toggle.checked = !toggle.checked;
      toggle.dispatchEvent(new Event("change"));
    } else if (key === "1" || key === "2" || key === "3") {
      this.setView((["front", "side", "top"] as ViewName[])[Number(key) - 1]);
    }
  }
}

const app = new App();
app.start().catch((error) => {
  console.error(error);
  window.__mannequin.lastError = String(error);
});
