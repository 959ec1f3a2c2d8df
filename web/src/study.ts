// Study mode (docs/web.md, "Study mode"; the server side in docs/study.md):
// the paper's user study (section 4) run in the page. A participant id
// fetches the participant's plan (two tasks, one per mode, order and
// reference poses randomised per participant by the server); each task
// shows a render of the reference pose (the same body shape as the
// mannequin), enforces its mode (manual: the sketch is off and the
// mannequin starts in the T-pose; sketch: sketch first, the prediction
// replaces the T-pose, then refine), times the participant and records
// every action (study-recorder.ts) until Done sends the final pose and
// shows the session's metrics.
//
// The page (main.ts) implements StudyHost and calls record() for every
// action; this module owns the study's own UI: the Study button's dialog,
// the bar with the timer and Done, the reference card and the locks'
// overlays. The state is saved in localStorage (STUDY_STATE_KEY), so a
// reload in mid-task carries on with the same session, clock and queue.
import { ApiClient, ApiError, ServerUnreachable } from "./api";
import { shapeFromJson, type ShapeJson } from "./body";
import {
  StudyClient,
  isTransient,
  type PlanTask,
  type SessionMetricsJson,
  type StudyMode,
  type StudyPlan,
} from "./study-api";
import {
  StudyRecorder,
  newRecorderState,
  reconcileWithServer,
  type RecorderState,
  type RecorderStatus,
} from "./study-recorder";
import { renderReference } from "./study-reference";
import { byTestId, toast } from "./ui";

export const STUDY_STATE_KEY = "mannequin.study.v1";
/** the queues of tasks left unfinished before all their events reached the server */
export const STUDY_UNSENT_KEY = "mannequin.study.unsent.v1";
/** what the query of /api/interpret is when the page sends none (docs/api.md): recorded for `study replay` */
export const INTERPRET_QUERY = { fit: true, alternatives: 3 };

/** What study mode needs from the page. */
export interface StudyHost {
  /** A task's working state: an empty sketch and the T-pose of `shape` (or this task's saved state after a reload). */
  beginTask(shape: ShapeJson, resume: boolean): void;
  /** Back to the session from before study mode. */
  endStudy(): void;
  /** sketch: no drawing (manual mode); pose: no 3D edits (sketch mode before the first prediction); study: study mode is on */
  setLocks(locks: { sketch: boolean; pose: boolean; study: boolean }): void;
  /** The current pose JSON (mannequin-pose/1, world frame, with joints). */
  poseJson(): Record<string, unknown>;
  /** A stroke or a drag is in progress. */
  busy(): boolean;
  /** The task's working state has an interpretation (sketch mode after a reload). */
  hasReading(): boolean;
}

type Phase = "off" | "enter" | "intro" | "task" | "saving" | "result" | "complete";

interface TaskRun {
  session: number;
  mode: StudyMode;
  reference: string;
  /** ms since the epoch */
  startedAt: number;
  /** ms since startedAt at Done */
  doneAt: number | null;
  /** a prediction has been shown (sketch mode: the 3D tools are on) */
  predicted: boolean;
  finalPose: Record<string, unknown> | null;
}

interface SavedState {
  version: 1;
  participant: string;
  phase: Phase;
  /** index into the plan's tasks */
  index: number;
  run: TaskRun | null;
  recorder: RecorderState | null;
  result: SessionMetricsJson | null;
}

/** What tests read through window.__mannequin.study(). */
export interface StudyHookState {
  phase: Phase;
  participant: string | null;
  task: number | null;
  tasks: number;
  mode: StudyMode | null;
  reference: string | null;
  session: number | null;
  recorder: RecorderStatus | null;
  result: SessionMetricsJson | null;
  referenceReady: boolean;
  locks: { sketch: boolean; pose: boolean };
}

const MODE_TITLE: Record<StudyMode, string> = {
  manual: "Manual posing",
  sketch: "Sketch, then refine",
};

const MODE_TEXT: Record<StudyMode, string> = {
  manual:
    "The mannequin starts in the T-pose. Pose it with the 3D tools only: drag the round handles (hands, feet, head, hips), click a body part to turn it with the rings. The sketch is off in this task.",
  sketch:
    "First sketch the figure in the reference's pose in the sketch pane (head, torso, cylinders for the limbs, circles at the joints); the mannequin takes the pose from your drawing. Then refine it with the 3D tools, and redraw parts if you like.",
};

function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  props: Partial<HTMLElementTagNameMap[K]> & { testid?: string; className?: string } = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  const { testid, ...rest } = props;
  Object.assign(e, rest);
  if (testid) e.dataset.testid = testid;
  e.append(...children);
  return e;
}

function clock(ms: number): string {
  const s = Math.max(0, Math.floor(ms / 1000));
  return `${String(Math.floor(s / 60)).padStart(2, "0")}:${String(s % 60).padStart(2, "0")}`;
}

const mm = (metres: number | undefined) => (typeof metres === "number" ? `${(metres * 1000).toFixed(1)} mm` : "—");
const secs = (s: number | undefined) => (typeof s === "number" ? `${s.toFixed(1)} s` : "—");
/** The plan with its shape in the page's form (every field, defaults for missing ones). */
function normalisePlan(plan: StudyPlan): StudyPlan {
  if (!Array.isArray(plan.tasks)) throw new Error("the server's study plan has no tasks");
  return { ...plan, shape: shapeFromJson(plan.shape) };
}

const sleep = (ms: number) => new Promise((r) => setTimeout(r, ms));

export class Study {
  private readonly host: StudyHost;
  private readonly client = new StudyClient();
  private readonly api = new ApiClient();
  private phase: Phase = "off";
  private participant = "";
  private plan: StudyPlan | null = null;
  private index = 0;
  private run: TaskRun | null = null;
  private recorder: RecorderState | null = null;
  private rec: StudyRecorder | null = null;
  /** the recorder's status when the last task was finished */
  private lastStatus: RecorderStatus | null = null;
  private result: SessionMetricsJson | null = null;
  private referenceUrl: string | null = null;
  private referenceFor: string | null = null;
  private referenceLoading: Promise<void> | null = null;
  private timer = 0;
  private locks = { sketch: false, pose: false };
  private leaveStep: "idle" | "confirm" | "anyway" = "idle";
  private leaveTimer = 0;
  private finishing = false;
  private error: string | null = null;
  private busyMessage: string | null = null;
  private readonly panel = byTestId("study-panel");
  private readonly body = byTestId("study-panel-body");
  private readonly bar = byTestId("study-bar");
  private readonly card: HTMLElement;
  private readonly sketchLock: HTMLElement;
  private readonly poseLock: HTMLElement;

  constructor(host: StudyHost) {
    this.host = host;
    this.card = el(
      "figure",
      { className: "study-reference-card", testid: "study-reference-card", hidden: true, title: "Click to enlarge" },
      el("img", { testid: "study-reference", alt: "The reference pose to match" }),
      el("figcaption", {}, "Reference: match this pose"),
    );
    this.card.addEventListener("click", () => this.card.classList.toggle("large"));
    this.sketchLock = el(
      "div",
      { className: "study-lock at-bottom", testid: "study-lock-sketch", hidden: true },
      el("p", {}, "Manual task: no sketching. Pose the mannequin with the 3D tools."),
    );
    this.poseLock = el(
      "div",
      { className: "study-lock", testid: "study-lock-pose", hidden: true },
      el("p", {}, "Sketch first: draw the pose in the sketch pane. The mannequin takes it; then refine it here."),
    );
    byTestId("sketch-area").append(this.sketchLock);
    byTestId("viewport").append(this.poseLock);
    byTestId("viewport").append(this.card);

    byTestId("btn-study").addEventListener("click", () => this.open());
    byTestId("btn-study-done").addEventListener("click", () => void this.done());
    byTestId("btn-study-leave").addEventListener("click", () => void this.leave());
    // Stop page shortcuts from reaching the page behind the dialog.
    this.panel.addEventListener("keydown", (e) => e.stopPropagation());
    window.addEventListener("pagehide", () => this.saveState());
    this.drainUnsent();
  }

  // ---- public -------------------------------------------------------------

  get active(): boolean {
    return this.phase !== "off";
  }

  /** One action of the participant; recorded while a task runs. */
  record(type: string, data: Record<string, unknown> = {}): void {
    if (this.phase !== "task" || !this.rec || !this.run) return;
    this.rec.record(type, data);
    if (type === "interpret" && this.run.mode === "sketch" && !this.run.predicted) {
      this.run.predicted = true;
      this.applyLocks();
      this.saveState();
    }
  }

  hookState(): StudyHookState {
    const task = this.plan?.tasks[this.index];
    return {
      phase: this.phase,
      participant: this.participant || null,
      task: this.phase === "off" || !this.plan ? null : this.index + 1,
      tasks: this.plan?.tasks.length ?? 0,
      mode: this.run?.mode ?? task?.mode ?? null,
      reference: this.run?.reference ?? task?.reference ?? null,
      session: this.run?.session ?? null,
      recorder: this.rec?.status ?? this.lastStatus,
      result: this.result,
      referenceReady: this.referenceUrl !== null && this.referenceFor === (task?.reference ?? null),
      locks: { ...this.locks },
    };
  }

  /** After a reload: carries on with the study that was running, if any. */
  async resume(): Promise<void> {
    let saved: SavedState | null = null;
    try {
      const text = localStorage.getItem(STUDY_STATE_KEY);
      if (text) saved = JSON.parse(text) as SavedState;
    } catch {
      saved = null;
    }
    if (!saved || saved.version !== 1 || !saved.participant || saved.phase === "off") return;
    this.participant = saved.participant;
    this.index = saved.index;
    this.run = saved.run;
    this.recorder = saved.recorder;
    this.result = saved.result;
    this.phase = "enter";
    this.showPanel();
    this.renderBusy("Loading the study plan…");
    this.plan = await this.fetchPlanPatiently();
    if (!this.plan) return;
    if (this.run && (saved.phase === "task" || saved.phase === "saving")) {
      // What the server has of the session (when it can be asked).
      let serverT = 0;
      try {
        const s = await this.client.session(this.run.session);
        if (this.recorder) reconcileWithServer(this.recorder, s.last_seq);
        if (typeof s.last_t === "number" && Number.isFinite(s.last_t)) serverT = s.last_t;
        if (s.finished && s.metrics) {
          this.recorder = null;
          this.result = s.metrics;
          this.setPhase("result");
          return;
        }
      } catch {
        // unreachable: carry on with what was saved; the recorder retries
      }
      if (saved.phase === "task") {
        // The clock goes on from the last recorded action: the time the page
        // was away (a reload, a crashed tab) is not time spent on the task.
        const lastT = Math.max(this.recorder?.lastT ?? 0, serverT);
        this.run.startedAt = performance.timeOrigin + performance.now() - lastT;
        if (this.recorder) this.recorder.lastT = lastT;
      }
      this.host.beginTask(this.plan.shape, true);
      if (this.recorder) this.startRecorder();
      void this.loadReference();
      if (saved.phase === "task") {
        this.enterTask();
        toast("Study: the task carries on where it was.");
      } else {
        this.setPhase("saving");
        void this.done();
      }
      return;
    }
    if (saved.phase === "result" && this.result) this.setPhase("result");
    else if (saved.phase === "complete" || this.index >= this.plan.tasks.length) this.setPhase("complete");
    else this.setPhase("intro");
  }

  // ---- flow ---------------------------------------------------------------

  private open(): void {
    if (this.phase !== "off") return;
    this.phase = "enter";
    this.error = null;
    this.showPanel();
    this.render();
    const input = this.body.querySelector<HTMLInputElement>('[data-testid="study-participant"]');
    input?.focus();
  }

  private async start(participant: string): Promise<void> {
    participant = participant.trim();
    if (!participant) {
      this.error = "Enter the participant's id (for example P01).";
      this.render();
      return;
    }
    this.renderBusy("Loading the study plan…");
    try {
      this.plan = normalisePlan(await this.client.plan(participant));
    } catch (error) {
      this.showError(error);
      return;
    }
    this.participant = participant;
    this.busyMessage = null;
    this.error = null;
    this.result = null;
    this.run = null;
    this.recorder = null;
    const next = this.plan.tasks.findIndex((t) => !t.session?.finished);
    this.index = next < 0 ? this.plan.tasks.length : next;
    this.setPhase(next < 0 ? "complete" : "intro");
    if (next > 0)
      toast(`${participant} has done ${next} of ${this.plan.tasks.length} tasks: carrying on with the next.`);
  }

  private async begin(): Promise<void> {
    const task = this.currentTask();
    if (!task || !this.plan) return;
    this.renderBusy("Starting the task…");
    let id: number;
    try {
      id = (
        await this.client.createSession({ participant: this.participant, mode: task.mode, reference: task.reference })
      ).id;
    } catch (error) {
      this.showError(error);
      return;
    }
    this.error = null;
    this.busyMessage = null;
    this.result = null;
    this.host.beginTask(this.plan.shape, false);
    this.run = {
      session: id,
      mode: task.mode,
      reference: task.reference,
      startedAt: performance.timeOrigin + performance.now(),
      doneAt: null,
      predicted: false,
      finalPose: null,
    };
    this.recorder = newRecorderState(id);
    this.startRecorder();
    this.enterTask();
    this.rec!.record("task_start", {
      task: task.task,
      of: this.plan.tasks.length,
      mode: task.mode,
      reference: task.reference,
      participant: this.participant,
      shape: this.plan.shape,
      pose: this.host.poseJson(),
      viewport: { width: window.innerWidth, height: window.innerHeight, dpr: window.devicePixelRatio || 1 },
      pointer: matchMedia("(pointer: coarse)").matches ? "coarse" : "fine",
      user_agent: navigator.userAgent,
    });
  }

  private enterTask(): void {
    this.setPhase("task");
    clearInterval(this.timer);
    this.timer = window.setInterval(() => this.renderBar(), 250);
  }

  /** Done: the last events, then /finish with the final pose, then the metrics. */
  private async done(): Promise<void> {
    if (this.finishing) return;
    this.finishing = true;
    try {
      await this.finishTask();
    } finally {
      this.finishing = false;
    }
  }

  private async finishTask(): Promise<void> {
    const run = this.run;
    const rec = this.rec;
    if (!run || !rec) return;
    if (this.phase === "task") {
      if (this.host.busy()) return;
      run.finalPose = this.host.poseJson();
      run.doneAt = rec.now();
      rec.record("task_done", { pose: run.finalPose, elapsed_ms: run.doneAt }, run.doneAt);
      clearInterval(this.timer);
      this.setPhase("saving");
    } else if (this.phase !== "saving") {
      return;
    }
    this.error = null;
    this.renderBusy("Saving the recording…");
    try {
      await rec.flush();
    } catch (error) {
      this.showError(`${(error as Error).message}. The events are kept; press Retry.`);
      return;
    }
    this.renderBusy("Scoring the pose…");
    let metrics: SessionMetricsJson;
    for (let attempt = 0; ; attempt++) {
      try {
        metrics = await this.client.finish(run.session, run.finalPose ?? this.host.poseJson());
        break;
      } catch (error) {
        if (error instanceof ApiError && error.status === 409) {
          // Finished already: the answer of an earlier try was lost on the way.
          try {
            const s = await this.client.session(run.session);
            if (s.metrics) {
              metrics = s.metrics;
              break;
            }
          } catch {
            // fall through to the error below
          }
        }
        if (isTransient(error)) {
          this.renderBusy(`Waiting for the server to score the pose (${(error as Error).message})…`);
          await sleep(Math.min(8000, 500 * 2 ** attempt));
          continue;
        }
        this.showError(`The pose could not be scored: ${(error as Error).message}`);
        return;
      }
    }
    rec.stop();
    this.lastStatus = rec.status;
    this.rec = null;
    this.recorder = null;
    this.result = metrics;
    this.busyMessage = null;
    this.setPhase("result");
  }

  private next(): void {
    if (!this.plan) return;
    this.index++;
    this.run = null;
    this.result = null;
    this.setPhase(this.index >= this.plan.tasks.length ? "complete" : "intro");
  }

  /** Leaves study mode (a running task is left unfinished, its events sent first). */
  private async leave(force = false): Promise<void> {
    const button = byTestId("btn-study-leave");
    const arm = (step: "confirm" | "anyway", label: string, ms: number) => {
      clearTimeout(this.leaveTimer);
      this.leaveStep = step;
      button.textContent = label;
      this.leaveTimer = window.setTimeout(() => {
        this.leaveStep = "idle";
        button.textContent = "Leave study";
      }, ms);
    };
    if (this.phase === "task" && !force && this.leaveStep === "idle") {
      arm("confirm", "Leave unfinished?", 4000);
      return;
    }
    const anyway = force || this.leaveStep === "anyway";
    clearTimeout(this.leaveTimer);
    this.leaveStep = "idle";
    button.textContent = "Leave study";
    if (this.rec) {
      const rec = this.rec;
      const flushed = await Promise.race([rec.flush().then(() => true), sleep(5000).then(() => false)]).catch(
        () => false,
      );
      if (!flushed && !anyway) {
        toast(
          `${rec.status.waiting} recorded events have not reached the server yet. Leave again to leave anyway: they are kept in this browser and sent when the server is back.`,
          "error",
          7000,
        );
        arm("anyway", "Leave anyway", 7000);
        return;
      }
      rec.stop();
    }
    clearInterval(this.timer);
    const waiting = this.recorder
      ? this.recorder.pending.length + this.recorder.outbox.reduce((n, b) => n + b.events.length, 0)
      : 0;
    if (this.run && this.recorder && waiting > 0) {
      // Left anyway: the queue is sent on in the background (and after a reload).
      const list = this.readUnsent();
      list.push({ startedAt: this.run.startedAt, recorder: this.recorder });
      this.writeUnsent(list);
      this.drainUnsent();
    }
    this.rec = null;
    this.phase = "off";
    this.run = null;
    this.recorder = null;
    this.plan = null;
    this.result = null;
    this.error = null;
    this.referenceUrl = null;
    this.referenceFor = null;
    localStorage.removeItem(STUDY_STATE_KEY);
    this.panel.hidden = true;
    this.bar.hidden = true;
    this.card.hidden = true;
    this.applyLocks();
    this.host.endStudy();
  }

  // ---- pieces -------------------------------------------------------------

  private currentTask(): PlanTask | null {
    return this.plan?.tasks[this.index] ?? null;
  }

  private startRecorder(): void {
    if (!this.run || !this.recorder) return;
    this.rec?.stop();
    this.rec = new StudyRecorder(this.client, this.recorder, {
      startedAt: this.run.startedAt,
      save: () => this.saveState(),
      onStatus: () => this.renderRecording(),
    });
    this.rec.start();
  }

  private readUnsent(): { startedAt: number; recorder: RecorderState }[] {
    try {
      const list = JSON.parse(localStorage.getItem(STUDY_UNSENT_KEY) ?? "[]") as unknown;
      return Array.isArray(list) ? (list as { startedAt: number; recorder: RecorderState }[]) : [];
    } catch {
      return [];
    }
  }

  private writeUnsent(list: { startedAt: number; recorder: RecorderState }[]): void {
    try {
      if (list.length === 0) localStorage.removeItem(STUDY_UNSENT_KEY);
      else localStorage.setItem(STUDY_UNSENT_KEY, JSON.stringify(list));
    } catch {
      // storage full or off
    }
  }

  private readonly draining = new Set<number>();

  /** Sends the queues of tasks that were left before their events were all sent. */
  private drainUnsent(): void {
    for (const entry of this.readUnsent()) {
      const session = entry.recorder.session;
      if (this.draining.has(session)) continue;
      this.draining.add(session);
      const state = entry.recorder;
      const update = () => {
        const list = this.readUnsent();
        const i = list.findIndex((e) => e.recorder.session === session);
        if (i >= 0) list[i] = { startedAt: entry.startedAt, recorder: state };
        this.writeUnsent(list);
      };
      const rec = new StudyRecorder(this.client, state, { startedAt: entry.startedAt, save: update, intervalMs: 3000 });
      const attempt = (): void => {
        rec.flush().then(
          () => {
            rec.stop();
            this.draining.delete(session);
            this.writeUnsent(this.readUnsent().filter((e) => e.recorder.session !== session));
          },
          () => window.setTimeout(attempt, 30_000),
        );
      };
      attempt();
    }
  }

  private async fetchPlanPatiently(): Promise<StudyPlan | null> {
    for (let attempt = 0; this.phase !== "off"; attempt++) {
      try {
        const plan = normalisePlan(await this.client.plan(this.participant));
        this.busyMessage = null;
        return plan;
      } catch (error) {
        if (!isTransient(error)) {
          this.phase = "enter";
          this.showError((error as Error).message);
          return null;
        }
        this.renderBusy("Waiting for the server to carry on with the study…");
        await sleep(Math.min(5000, 500 * 2 ** attempt));
      }
    }
    return null;
  }

  /** The reference render of the current task (a GLB of the reference pose from /api/export, drawn once). */
  private loadReference(): Promise<void> {
    const task = this.currentTask();
    if (!task) return Promise.resolve();
    if (this.referenceFor === task.reference && this.referenceUrl) return Promise.resolve();
    if (this.referenceLoading) return this.referenceLoading;
    const reference = task.reference;
    this.referenceLoading = (async () => {
      for (let attempt = 0; this.phase !== "off"; attempt++) {
        try {
          const pose = { ...task.pose, shape: { ...this.plan!.shape, ...((task.pose.shape as object) ?? {}) } };
          const glb = await (await this.api.exportPose(pose, "glb")).arrayBuffer();
          this.referenceUrl = await renderReference(glb);
          this.referenceFor = reference;
          break;
        } catch (error) {
          if (!(error instanceof ServerUnreachable) || attempt > 20) {
            toast(`The reference could not be shown: ${(error as Error).message}`, "error", 6000);
            break;
          }
          await sleep(1000);
        }
      }
      this.referenceLoading = null;
      this.render();
    })();
    return this.referenceLoading;
  }

  private setPhase(phase: Phase): void {
    this.phase = phase;
    this.saveState();
    // Behind the intro the next task's start already shows: the T-pose, an empty sketch.
    if (phase === "intro" && this.plan) this.host.beginTask(this.plan.shape, false);
    if (phase === "intro" || phase === "task") void this.loadReference();
    this.render();
  }

  private applyLocks(): void {
    const inTask = this.phase === "task";
    const mode = this.run?.mode;
    this.locks = {
      sketch: this.phase !== "off" && !(inTask && mode === "sketch"),
      pose: this.phase !== "off" && !(inTask && (mode === "manual" || this.run?.predicted === true)),
    };
    if (inTask && mode === "sketch" && !this.run!.predicted && this.host.hasReading()) {
      this.run!.predicted = true;
      this.locks.pose = false;
    }
    this.host.setLocks({ ...this.locks, study: this.phase !== "off" });
    this.sketchLock.hidden = !(inTask && this.locks.sketch);
    this.poseLock.hidden = !(inTask && this.locks.pose);
  }

  private saveState(): void {
    if (this.phase === "off") return;
    const state: SavedState = {
      version: 1,
      participant: this.participant,
      phase: this.phase === "enter" ? "intro" : this.phase,
      index: this.index,
      run: this.run,
      recorder: this.recorder,
      result: this.result,
    };
    if (this.phase === "enter" && !this.plan) return;
    try {
      localStorage.setItem(STUDY_STATE_KEY, JSON.stringify(state));
    } catch {
      // storage full or off: the queue lives on in the page
    }
  }

  // ---- rendering ----------------------------------------------------------

  private showPanel(): void {
    this.panel.hidden = false;
  }

  /**
   * Ends a busy step with its failure in the dialog: the message, or for a
   * request's error what it says (that the server cannot be reached, or
   * the server's own message).
   */
  private showError(failure: unknown): void {
    if (typeof failure === "string") this.error = failure;
    else if (failure instanceof ServerUnreachable)
      this.error = "The server cannot be reached; try again when it is back.";
    else this.error = (failure as Error).message;
    this.busyMessage = null;
    this.render();
  }

  private renderBusy(message: string): void {
    this.busyMessage = message;
    this.render();
  }

  private render(): void {
    const showPanel = this.phase !== "off" && this.phase !== "task";
    this.panel.hidden = !showPanel;
    this.bar.hidden = !(
      this.phase === "task" ||
      this.phase === "saving" ||
      this.phase === "result" ||
      this.phase === "intro"
    );
    this.applyLocks();
    this.renderCard();
    this.renderBar();
    if (showPanel) this.renderPanel();
  }

  private renderCard(): void {
    const img = this.card.querySelector("img")!;
    const task = this.currentTask();
    const ready = this.referenceUrl && task && this.referenceFor === task.reference;
    const show = (this.phase === "task" || this.phase === "saving") && !!ready;
    this.card.hidden = !show;
    if (ready && img.src !== this.referenceUrl) img.src = this.referenceUrl!;
    if (!show) return;
    // Manual tasks have the sketch pane free: the reference goes there, large.
    const home = this.run?.mode === "manual" ? byTestId("sketch-area") : byTestId("viewport");
    if (this.card.parentElement !== home) home.append(this.card);
    this.card.classList.toggle("in-sketch", this.run?.mode === "manual");
  }

  private renderBar(): void {
    if (this.bar.hidden) return;
    const task = this.currentTask();
    const n = this.plan?.tasks.length ?? 0;
    byTestId("study-task").textContent = task
      ? `${this.participant} · task ${this.index + 1} of ${n} · ${MODE_TITLE[this.run?.mode ?? task.mode]}`
      : this.participant;
    const timer = byTestId("study-timer");
    const limit = (this.plan?.time_limit_s ?? 600) * 1000;
    const run = this.run;
    const elapsed = run ? (run.doneAt ?? performance.timeOrigin + performance.now() - run.startedAt) : 0;
    timer.textContent = `${clock(elapsed)} / ${clock(limit)}`;
    timer.classList.toggle("over", elapsed > limit);
    timer.title = elapsed > limit ? "Time is up: press Done" : "Time on this task, and the time it should take at most";
    const done = byTestId<HTMLButtonElement>("btn-study-done");
    done.disabled = this.phase !== "task";
    this.renderRecording();
  }

  private renderRecording(): void {
    const out = byTestId("study-recording");
    const s = this.rec?.status;
    out.classList.toggle("error", !!s?.error);
    if (!s) {
      out.textContent = "";
      return;
    }
    if (s.error) {
      out.textContent = s.transient
        ? `● Server unreachable: ${s.waiting} event${s.waiting === 1 ? "" : "s"} kept, retrying`
        : `● Refused by the server (${s.error}); ${s.waiting} events kept`;
    } else if (s.waiting > 0) {
      out.textContent = `● Recording (${s.waiting} to send)`;
    } else {
      out.textContent = `● Recording (${s.acked} saved)`;
    }
    out.title = `Events recorded: ${s.recorded}, acknowledged by the server: ${s.acked}, batches: ${s.lastAckedSeq}`;
  }

  private renderPanel(): void {
    const body = this.body;
    body.replaceChildren();
    const actions = el("div", { className: "study-actions" });
    const button = (testid: string, text: string, onClick: () => void, primary = false) => {
      const b = el("button", { type: "button", testid, textContent: text, className: primary ? "primary" : "" });
      b.addEventListener("click", onClick);
      actions.append(b);
      return b;
    };
    const error = el("p", { className: "study-error", testid: "study-error", hidden: !this.error }, this.error ?? "");
    const busy = el(
      "p",
      { className: "study-busy", testid: "study-busy", hidden: !this.busyMessage },
      this.busyMessage ?? "",
    );
    const task = this.currentTask();
    const n = this.plan?.tasks.length ?? 0;

    if (this.phase === "enter") {
      const input = el("input", {
        type: "text",
        testid: "study-participant",
        placeholder: "e.g. P01",
        value: this.participant,
        autocomplete: "off",
        maxLength: 100,
      });
      input.addEventListener("keydown", (e) => {
        if (e.key === "Enter") void this.start(input.value);
      });
      body.append(
        el("h2", { id: "study-title" }, "Study mode"),
        el(
          "p",
          {},
          "Each task shows a reference figure: pose the mannequin to match it as closely as you can, then press Done. " +
            "There are two tasks, one posing with the 3D tools only and one sketching first. " +
            "Everything you do is recorded for the study. To practise first, use the page outside study mode.",
        ),
        el("label", { className: "study-field" }, "Participant id ", input),
        busy,
        error,
        actions,
      );
      button("study-start", "Start", () => void this.start(input.value), true).disabled = !!this.busyMessage;
      button("study-cancel", "Cancel", () => void this.leave(true));
      return;
    }

    if (this.phase === "intro" && task) {
      const preview = el("div", { className: "study-preview" });
      if (this.referenceUrl && this.referenceFor === task.reference) {
        preview.append(el("img", { src: this.referenceUrl, alt: "The reference pose", testid: "study-preview" }));
      } else {
        preview.append(el("span", { className: "study-busy" }, "Rendering the reference…"));
      }
      body.append(
        el("h2", { id: "study-title" }, `Task ${this.index + 1} of ${n}: ${MODE_TITLE[task.mode]}`),
        el(
          "div",
          { className: "study-intro" },
          preview,
          el(
            "div",
            {},
            el("p", {}, MODE_TEXT[task.mode]),
            el(
              "p",
              {},
              `Match the green reference figure (it stays in view during the task). Take up to ${Math.round((this.plan?.time_limit_s ?? 600) / 60)} minutes; the clock starts when you press Begin. Press Done when you are satisfied.`,
            ),
          ),
        ),
        busy,
        error,
        actions,
      );
      button("study-begin", "Begin", () => void this.begin(), true).disabled = !!this.busyMessage;
      button("study-leave", "Leave study", () => void this.leave(true));
      return;
    }

    if (this.phase === "saving") {
      body.append(el("h2", { id: "study-title" }, "Saving the task"), busy, error, actions);
      if (this.error) {
        button(
          "study-retry",
          "Retry",
          () => {
            this.rec?.retryNow();
            void this.done();
          },
          true,
        );
        // Leaving keeps the events: they are sent on in the background.
        button("study-leave", "Leave study", () => void this.leave(true));
      }
      return;
    }

    if (this.phase === "result") {
      const m = this.result ?? {};
      const rows: [string, string, string][] = [["", "Chamfer", "Joint error (MPJPE)"]];
      rows.push(["Your pose", mm(m.final?.chamfer), mm(m.final?.joint3d)]);
      if (m.prediction) rows.push(["The sketch's prediction", mm(m.prediction.chamfer), mm(m.prediction.joint3d)]);
      rows.push(["The T-pose, for comparison", mm(m.canonical?.chamfer), mm(m.canonical?.joint3d)]);
      const table = el("table", { className: "study-metrics", testid: "study-metrics" });
      rows.forEach((r, i) => {
        const tr = el("tr");
        for (const c of r) tr.append(el(i === 0 ? "th" : "td", {}, c));
        table.append(tr);
      });
      const time = m.time;
      body.append(
        el("h2", { id: "study-title" }, `Task ${this.index + 1} of ${n} done`),
        table,
        el(
          "p",
          { testid: "study-time" },
          `Time: ${secs(time?.total_s)} (sketching ${secs(time?.sketching_s)}, refining in 3D ${secs(time?.refining_s)}).`,
        ),
        error,
        actions,
      );
      const last = this.index + 1 >= n;
      button("study-next", last ? "Finish" : "Next task", () => this.next(), true);
      if (!last) button("study-leave", "Leave study", () => void this.leave(true));
      return;
    }

    if (this.phase === "complete") {
      body.append(
        el("h2", { id: "study-title" }, "All tasks done — thank you"),
        el("p", {}, `${this.participant} has finished all ${n} tasks of the study.`),
        actions,
      );
      button("study-leave", "Leave study", () => void this.leave(true), true);
    }
  }
}
