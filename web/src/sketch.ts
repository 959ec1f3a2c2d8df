// The sketch canvas: pointer input (pen with pressure, touch, mouse), the
// pen and the stroke eraser, and the drawing of the strokes with the
// interpreter's reading on top (each stroke in its body part's colour, the
// joints as dots on a thin skeleton).
//
// Sketch coordinates are pixels of the "paper" (sketch.width x height,
// y down), which is fitted into the canvas whatever its size, so a window
// resize or a tablet turned upright never moves the drawing.
import { JOINT_NAMES, JOINT_PARENTS, partColour } from "./body";
import type { Reading, Sketch, Stroke, Vec2 } from "./state";

export type Tool = "pen" | "eraser";

export interface SketchCallbacks {
  /** a finished pen stroke, in sketch pixels */
  onStroke(stroke: Omit<Stroke, "id">): void;
  /** the strokes one eraser gesture touched */
  onErase(ids: number[]): void;
}

const INK = "#23262b";
const BASE_WIDTH = 2.4; // sketch pixels
const PAD = 10; // CSS pixels around the paper
const ERASER_RADIUS = 12; // CSS pixels

interface LiveStroke {
  pointerId: number;
  pointerType: string;
  points: Vec2[];
  pressure: number[];
  t: number[];
  t0: number;
}

interface EraseGesture {
  pointerId: number;
  ids: Set<number>;
  last: Vec2 | null;
}

export class SketchCanvas {
  readonly canvas: HTMLCanvasElement;
  private readonly area: HTMLElement;
  private readonly paper: HTMLElement;
  private readonly ctx: CanvasRenderingContext2D;
  private readonly callbacks: SketchCallbacks;
  private sketch: Sketch = { width: 600, height: 700, strokes: [] };
  private reading: Reading | null = null;
  private showReading = true;
  private tool: Tool = "pen";
  private live: LiveStroke | null = null;
  private erase: EraseGesture | null = null;
  private eraserAt: Vec2 | null = null;
  private lastPenTime = -Infinity;
  private frame = 0;
  private view = { scale: 1, x: 0, y: 0, cssWidth: 1, cssHeight: 1 };
  /** the canvas' client rectangle, fixed while a stroke is drawn */
  private gestureRect: DOMRect | null = null;
  private resizePending = false;
  private readonly resizeObserver: ResizeObserver;
  private readonly listeners: [string, EventListener][] = [];

  constructor(area: HTMLElement, canvas: HTMLCanvasElement, paper: HTMLElement, callbacks: SketchCallbacks) {
    this.area = area;
    this.canvas = canvas;
    this.paper = paper;
    this.callbacks = callbacks;
    const ctx = canvas.getContext("2d");
    if (!ctx) throw new Error("the browser gave no 2D canvas");
    this.ctx = ctx;
    this.listen("pointerdown", (e) => this.onPointerDown(e as PointerEvent));
    this.listen("pointermove", (e) => this.onPointerMove(e as PointerEvent));
    this.listen("pointerup", (e) => this.onPointerUp(e as PointerEvent, false));
    this.listen("pointercancel", (e) => this.onPointerUp(e as PointerEvent, true));
    this.listen("pointerleave", () => {
      this.eraserAt = null;
      this.requestDraw();
    });
    this.listen("contextmenu", (e) => e.preventDefault());
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(area);
    this.resize();
  }

  /** The size a new, empty paper gets: the canvas area in CSS pixels. */
  areaSize(): { width: number; height: number } {
    const r = this.area.getBoundingClientRect();
    return {
      width: Math.max(200, Math.round(r.width - 2 * PAD)),
      height: Math.max(200, Math.round(r.height - 2 * PAD)),
    };
  }

  setTool(tool: Tool): void {
    this.tool = tool;
    this.area.classList.toggle("eraser", tool === "eraser");
    this.requestDraw();
  }

  getTool(): Tool {
    return this.tool;
  }

  show(sketch: Sketch, reading: Reading | null): void {
    const resized = sketch.width !== this.sketch.width || sketch.height !== this.sketch.height;
    this.sketch = sketch;
    this.reading = reading;
    if (resized) this.layout();
    this.requestDraw();
  }

  setShowReading(show: boolean): void {
    this.showReading = show;
    this.requestDraw();
  }

  /** Is a stroke being drawn right now. */
  get drawing(): boolean {
    return this.live !== null || this.erase !== null;
  }

  /** Sketch pixels -> client (page) coordinates. */
  toClient(p: Vec2): Vec2 {
    const r = this.gestureRect ?? this.canvas.getBoundingClientRect();
    return [r.left + this.view.x + p[0] * this.view.scale, r.top + this.view.y + p[1] * this.view.scale];
  }

  /** Client coordinates -> sketch pixels. */
  toSketch(clientX: number, clientY: number): Vec2 {
    const r = this.gestureRect ?? this.canvas.getBoundingClientRect();
    return [(clientX - r.left - this.view.x) / this.view.scale, (clientY - r.top - this.view.y) / this.view.scale];
  }

  resize(): void {
    if (this.live || this.erase) {
      // A layout change in mid-stroke (a banner, a rotation) waits for the stroke's end.
      this.resizePending = true;
      return;
    }
    this.resizePending = false;
    const r = this.area.getBoundingClientRect();
    const dpr = Math.min(window.devicePixelRatio || 1, 3);
    this.view.cssWidth = Math.max(1, r.width);
    this.view.cssHeight = Math.max(1, r.height);
    this.canvas.width = Math.round(this.view.cssWidth * dpr);
    this.canvas.height = Math.round(this.view.cssHeight * dpr);
    this.layout();
    this.draw();
  }

  dispose(): void {
    this.resizeObserver.disconnect();
    for (const [type, listener] of this.listeners) this.canvas.removeEventListener(type, listener);
    cancelAnimationFrame(this.frame);
  }

  /** Fits the paper into the canvas, centred. */
  private layout(): void {
    const { cssWidth, cssHeight } = this.view;
    const scale = Math.max(
      0.05,
      Math.min((cssWidth - 2 * PAD) / this.sketch.width, (cssHeight - 2 * PAD) / this.sketch.height),
    );
    this.view.scale = scale;
    this.view.x = (cssWidth - this.sketch.width * scale) / 2;
    this.view.y = (cssHeight - this.sketch.height * scale) / 2;
    Object.assign(this.paper.style, {
      left: `${this.view.x}px`,
      top: `${this.view.y}px`,
      width: `${this.sketch.width * scale}px`,
      height: `${this.sketch.height * scale}px`,
    });
  }

  private listen(type: string, listener: EventListener): void {
    this.canvas.addEventListener(type, listener);
    this.listeners.push([type, listener]);
  }

  private onPointerDown(e: PointerEvent): void {
    if (e.pointerType === "mouse" && e.button !== 0) return;
    if (e.pointerType === "pen") this.lastPenTime = e.timeStamp;
    // Palm rejection: while a pen is in use, touches do not draw.
    if (e.pointerType === "touch" && e.timeStamp - this.lastPenTime < 3000) return;
    if (this.live || this.erase) return; // a second finger while drawing
    e.preventDefault();
    capturePointer(this.canvas, e.pointerId);
    this.gestureRect = this.canvas.getBoundingClientRect();
    const p = this.toSketch(e.clientX, e.clientY);
    if (this.tool === "eraser") {
      this.erase = { pointerId: e.pointerId, ids: new Set(), last: null };
      this.eraseAlong(p);
    } else {
      this.live = {
        pointerId: e.pointerId,
        pointerType: e.pointerType,
        points: [],
        pressure: [],
        t: [],
        t0: e.timeStamp,
      };
      this.addPoint(p, e);
    }
    this.requestDraw();
  }

  private onPointerMove(e: PointerEvent): void {
    if (e.pointerType === "pen") this.lastPenTime = e.timeStamp;
    const events = typeof e.getCoalescedEvents === "function" ? e.getCoalescedEvents() : [];
    const all = events.length > 0 ? events : [e];
    if (this.live && e.pointerId === this.live.pointerId) {
      for (const ev of all) this.addPoint(this.toSketch(ev.clientX, ev.clientY), ev);
      this.requestDraw();
    } else if (this.erase && e.pointerId === this.erase.pointerId) {
      for (const ev of all) this.eraseAlong(this.toSketch(ev.clientX, ev.clientY));
      this.eraserAt = this.toSketch(e.clientX, e.clientY);
      this.requestDraw();
    } else if (this.tool === "eraser" && e.pointerType !== "touch") {
      this.eraserAt = this.toSketch(e.clientX, e.clientY);
      this.requestDraw();
    }
  }

  private onPointerUp(e: PointerEvent, cancelled: boolean): void {
    if (this.live && e.pointerId === this.live.pointerId) {
      if (!cancelled) this.addPoint(this.toSketch(e.clientX, e.clientY), e);
      const live = this.live;
      this.live = null;
      if (live.points.length > 0) {
        const stroke: Omit<Stroke, "id"> = {
          points: live.points.map(([x, y]) => [round3(x), round3(y)]),
          t: live.t.map((t) => Math.round(t * 1e4) / 1e4),
        };
        if (live.pointerType === "pen") stroke.pressure = live.pressure.map((p) => Math.round(p * 1e4) / 1e4);
        this.callbacks.onStroke(stroke);
      }
    } else if (this.erase && e.pointerId === this.erase.pointerId) {
      const ids = [...this.erase.ids];
      this.erase = null;
      if (ids.length > 0) this.callbacks.onErase(ids);
    } else {
      return;
    }
    this.gestureRect = null;
    if (this.resizePending) this.resize();
    this.requestDraw();
  }

  private addPoint(p: Vec2, e: PointerEvent): void {
    const live = this.live!;
    const last = live.points[live.points.length - 1];
    const minStep = 0.6 / this.view.scale;
    if (last && Math.hypot(p[0] - last[0], p[1] - last[1]) < minStep) return;
    live.points.push([clamp(p[0], 0, this.sketch.width), clamp(p[1], 0, this.sketch.height)]);
    live.pressure.push(clamp(e.pressure || 0.5, 0, 1));
    live.t.push(Math.max(0, (e.timeStamp - live.t0) / 1000));
  }

  private eraseAlong(p: Vec2): void {
    const gesture = this.erase!;
    const r = ERASER_RADIUS / this.view.scale;
    const from = gesture.last ?? p;
    for (const stroke of this.sketch.strokes) {
      if (gesture.ids.has(stroke.id)) continue;
      if (strokeNearSegment(stroke, from, p, r)) gesture.ids.add(stroke.id);
    }
    gesture.last = p;
  }

  private requestDraw(): void {
    if (this.frame) return;
    this.frame = requestAnimationFrame(() => {
      this.frame = 0;
      this.draw();
    });
  }

  private draw(): void {
    const ctx = this.ctx;
    const dpr = this.canvas.width / this.view.cssWidth;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.setTransform(dpr * this.view.scale, 0, 0, dpr * this.view.scale, dpr * this.view.x, dpr * this.view.y);
    ctx.lineCap = "round";
    ctx.lineJoin = "round";

    const reading = this.showReading ? this.reading : null;
    const partOf = new Map<number, string>();
    if (reading) reading.strokeIds.forEach((id, i) => partOf.set(id, reading.parts[i] ?? "unknown"));
    const erasing = this.erase?.ids;
    for (const stroke of this.sketch.strokes) {
      let colour = INK;
      let widthScale = 1;
      if (erasing?.has(stroke.id)) {
        colour = "rgba(214, 40, 40, 0.35)";
      } else if (partOf.has(stroke.id)) {
        colour = partColour(partOf.get(stroke.id));
        widthScale = 1.25;
      }
      drawStroke(ctx, stroke.points, stroke.pressure, colour, widthScale);
    }
    if (this.live) {
      drawStroke(ctx, this.live.points, this.live.pointerType === "pen" ? this.live.pressure : undefined, INK, 1);
    }
    if (reading) this.drawJoints(ctx, reading);
    if (this.tool === "eraser" && this.eraserAt) {
      ctx.beginPath();
      ctx.arc(this.eraserAt[0], this.eraserAt[1], ERASER_RADIUS / this.view.scale, 0, 2 * Math.PI);
      ctx.lineWidth = 1 / this.view.scale;
      ctx.strokeStyle = "rgba(214, 40, 40, 0.8)";
      ctx.stroke();
    }
  }

  private drawJoints(ctx: CanvasRenderingContext2D, reading: Reading): void {
    const px = 1 / this.view.scale; // one CSS pixel in sketch units
    ctx.lineWidth = 1.5 * px;
    ctx.strokeStyle = "rgba(30, 34, 40, 0.45)";
    ctx.setLineDash([4 * px, 3 * px]);
    ctx.beginPath();
    JOINT_NAMES.forEach((name, j) => {
      const parent = JOINT_PARENTS[j];
      if (parent < 0) return;
      const a = reading.joints[JOINT_NAMES[parent]];
      const b = reading.joints[name];
      if (!a || !b) return;
      ctx.moveTo(a[0], a[1]);
      ctx.lineTo(b[0], b[1]);
    });
    ctx.stroke();
    ctx.setLineDash([]);
    for (const name of JOINT_NAMES) {
      const p = reading.joints[name];
      if (!p) continue;
      const confident = (reading.confidence[name] ?? 1) >= 0.3;
      ctx.beginPath();
      ctx.arc(p[0], p[1], 4 * px, 0, 2 * Math.PI);
      ctx.fillStyle = name.startsWith("left") ? "#d62728" : name.startsWith("right") ? "#1f5fbf" : "#30343a";
      ctx.globalAlpha = confident ? 1 : 0.45;
      ctx.fill();
      ctx.lineWidth = 1.5 * px;
      ctx.strokeStyle = "#fff";
      ctx.stroke();
      ctx.globalAlpha = 1;
    }
  }
}

function drawStroke(
  ctx: CanvasRenderingContext2D,
  points: readonly Vec2[],
  pressure: readonly number[] | undefined,
  colour: string,
  widthScale: number,
): void {
  if (points.length === 0) return;
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  if (points.length === 1) {
    ctx.beginPath();
    ctx.arc(points[0][0], points[0][1], (BASE_WIDTH * widthScale) / 2, 0, 2 * Math.PI);
    ctx.fill();
    return;
  }
  if (!pressure) {
    ctx.lineWidth = BASE_WIDTH * widthScale;
    ctx.beginPath();
    ctx.moveTo(points[0][0], points[0][1]);
    for (let i = 1; i < points.length; i++) ctx.lineTo(points[i][0], points[i][1]);
    ctx.stroke();
    return;
  }
  for (let i = 1; i < points.length; i++) {
    const p = 0.5 * ((pressure[i - 1] ?? 0.5) + (pressure[i] ?? 0.5));
    ctx.lineWidth = BASE_WIDTH * widthScale * (0.35 + 1.3 * p);
    ctx.beginPath();
    ctx.moveTo(points[i - 1][0], points[i - 1][1]);
    ctx.lineTo(points[i][0], points[i][1]);
    ctx.stroke();
  }
}

/** Does any segment of the stroke pass within r of the segment a-b. */
function strokeNearSegment(stroke: Stroke, a: Vec2, b: Vec2, r: number): boolean {
  const pts = stroke.points;
  if (pts.length === 1) return pointSegmentDistance(pts[0], a, b) <= r;
  for (let i = 1; i < pts.length; i++) {
    if (segmentDistance(pts[i - 1], pts[i], a, b) <= r) return true;
  }
  return false;
}

function pointSegmentDistance(p: Vec2, a: Vec2, b: Vec2): number {
  const dx = b[0] - a[0];
  const dy = b[1] - a[1];
  const len2 = dx * dx + dy * dy;
  const t = len2 > 0 ? clamp(((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2, 0, 1) : 0;
  return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

function segmentDistance(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2): number {
  if (segmentsCross(p0, p1, q0, q1)) return 0;
  return Math.min(
    pointSegmentDistance(p0, q0, q1),
    pointSegmentDistance(p1, q0, q1),
    pointSegmentDistance(q0, p0, p1),
    pointSegmentDistance(q1, p0, p1),
  );
}

function segmentsCross(a: Vec2, b: Vec2, c: Vec2, d: Vec2): boolean {
  const cross = (o: Vec2, p: Vec2, q: Vec2) => (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0]);
  const d1 = cross(c, d, a);
  const d2 = cross(c, d, b);
  const d3 = cross(a, b, c);
  const d4 = cross(a, b, d);
  return d1 * d2 < 0 && d3 * d4 < 0;
}

/** Keeps the pointer's events coming here when it leaves the element (if the browser can). */
export function capturePointer(el: Element, pointerId: number): void {
  try {
    el.setPointerCapture(pointerId);
  } catch {
    // a synthetic or already released pointer: drawing works without capture
  }
}

function clamp(v: number, lo: number, hi: number): number {
  return Math.min(hi, Math.max(lo, v));
}

function round3(v: number): number {
  return Math.round(v * 1000) / 1000;
}
