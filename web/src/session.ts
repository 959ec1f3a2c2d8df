// Files the page writes and reads: the session file (sketch + pose +
// reading, docs/web.md), the pose JSON posted to /api/export, and the SVG
// of the sketch (the writer's form of docs/sketch-formats.md).
import { JOINT_NAMES, shapeFromJson, type ShapeJson } from "./body";
import type { InterpretResponse, SketchJson } from "./api";
import type { AlternativePose, PoseState, Reading, Sketch, Stroke, Vec2, Vec3 } from "./state";

export const SESSION_FORMAT = "mannequin-session/1";

/** The pose JSON (mannequin-pose/1, frame "world") of a page pose. */
export function poseToJson(pose: PoseState, jointPositions?: Float64Array): Record<string, unknown> {
  const json: Record<string, unknown> = {
    format: "mannequin-pose/1",
    skeleton: "smpl24",
    frame: "world",
    global_orient: pose.axisAngle.slice(0, 3),
    body_pose: pose.axisAngle.slice(3, 72),
    transl: [...pose.translation],
    shape: { ...pose.shape },
  };
  if (jointPositions) {
    const joints: Record<string, { position: number[] }> = {};
    JOINT_NAMES.forEach((name, j) => {
      joints[name] = {
        position: [0, 1, 2].map((k) => round6(jointPositions[3 * j + k] - jointPositions[k])),
      };
    });
    json.joints = joints;
  }
  return json;
}

/** A page pose from a pose JSON's rotations (translation as given, or the origin). */
export function poseFromJson(json: unknown, fallbackShape?: ShapeJson): PoseState {
  const j = json as Record<string, unknown>;
  const go = j?.global_orient;
  const bp = j?.body_pose;
  if (!Array.isArray(go) || go.length !== 3 || !Array.isArray(bp) || bp.length !== 69) {
    throw new Error("a pose needs global_orient (3 numbers) and body_pose (69 numbers)");
  }
  const axisAngle = [...go, ...bp].map(Number);
  if (!axisAngle.every(Number.isFinite)) throw new Error("the pose holds a value that is not a number");
  const t = Array.isArray(j.transl) && j.transl.length === 3 ? (j.transl.map(Number) as Vec3) : ([0, 0, 0] as Vec3);
  if (!t.every(Number.isFinite)) throw new Error("the pose translation is not a number");
  const shape = j.shape ? shapeFromJson(j.shape) : fallbackShape ? { ...fallbackShape } : shapeFromJson(null);
  return { axisAngle, translation: t, shape };
}

export function sketchToJson(sketch: Sketch): SketchJson {
  return {
    width: sketch.width,
    height: sketch.height,
    strokes: sketch.strokes.map((s) => {
      const out: SketchJson["strokes"][number] = { points: s.points.map((p) => [p[0], p[1]]) };
      if (s.pressure && s.pressure.length === s.points.length) out.pressure = [...s.pressure];
      if (s.t && s.t.length === s.points.length) out.t = [...s.t];
      return out;
    }),
  };
}

/** The reading of an interpreter answer for the strokes that were sent. */
export function readingFromResponse(response: InterpretResponse, strokeIds: number[], ms: number): Reading {
  const joints: Record<string, Vec2> = {};
  for (const [name, joint] of Object.entries(response.joints ?? {})) {
    if (joint.image) joints[name] = [joint.image[0], joint.image[1]];
  }
  const parts = strokeIds.map((_, i) => response.parts?.[i] ?? "unknown");
  return { strokeIds, parts, joints, confidence: { ...(response.confidence ?? {}) }, ms };
}

/** The SVG of a sketch, one path per stroke, parts from the reading. */
export function sketchToSvg(sketch: Sketch, reading: Reading | null): string {
  const partOf = new Map<number, string>();
  reading?.strokeIds.forEach((id, i) => partOf.set(id, reading.parts[i]));
  const n = (v: number, digits = 3) => String(Number(v.toFixed(digits)));
  const lines = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${n(sketch.width)}" height="${n(sketch.height)}" ` +
      `viewBox="0 0 ${n(sketch.width)} ${n(sketch.height)}" stroke-linecap="round" stroke-linejoin="round">`,
  ];
  for (const stroke of sketch.strokes) {
    const [first, ...rest] = stroke.points;
    const d =
      rest.length === 0
        ? `M ${n(first[0])} ${n(first[1])} Z`
        : `M ${n(first[0])} ${n(first[1])} L ${rest.map((p) => `${n(p[0])} ${n(p[1])}`).join(" ")}`;
    let attrs = `d="${d}" fill="none" stroke="#000000" stroke-width="2"`;
    const part = partOf.get(stroke.id);
    if (part && part !== "unknown") attrs += ` data-part="${part}"`;
    if (stroke.pressure && stroke.pressure.length === stroke.points.length) {
      attrs += ` data-pressure="${stroke.pressure.map((p) => n(p, 4)).join(" ")}"`;
    }
    if (stroke.t && stroke.t.length === stroke.points.length) {
      attrs += ` data-t="${stroke.t.map((t) => n(t, 4)).join(" ")}"`;
    }
    lines.push(`  <path ${attrs}/>`);
  }
  lines.push("</svg>", "");
  return lines.join("\n");
}

export interface SessionData {
  sketch: Sketch;
  pose: PoseState;
  reading: Reading | null;
  alternatives: AlternativePose[];
  alternativeIndex: number;
  pins: string[];
  reference: { image: string; opacity: number } | null;
}

/** The session file's JSON (docs/web.md). */
export function sessionToJson(data: SessionData, jointPositions?: Float64Array): Record<string, unknown> {
  const index = new Map(data.sketch.strokes.map((s, i) => [s.id, i]));
  return {
    format: SESSION_FORMAT,
    saved: new Date().toISOString(),
    sketch: sketchToJson(data.sketch),
    pose: poseToJson(data.pose, jointPositions),
    reading: data.reading
      ? {
          strokes: data.reading.strokeIds.map((id) => index.get(id) ?? -1),
          parts: data.reading.parts,
          joints: data.reading.joints,
          confidence: data.reading.confidence,
          ms: data.reading.ms,
        }
      : null,
    alternatives: data.alternatives.map((a) => ({
      description: a.description,
      score: a.score,
      ...poseToJson(a.pose),
    })),
    alternative: data.alternativeIndex,
    pins: data.pins,
    reference: data.reference,
  };
}

/** Is this parsed JSON a saved session (and not, say, a sketch JSON file to read). */
export function isSessionJson(json: unknown): boolean {
  return !!json && typeof json === "object" && (json as Record<string, unknown>).format === SESSION_FORMAT;
}

/**
 * A drawing read by /api/trace (its own pixels, y down) on a new paper the
 * size of `area` at most, its aspect kept: the strokes are scaled with it,
 * so the pen draws on at its usual width.
 */
export function sketchOnPaper(
  drawing: SketchJson,
  area: { width: number; height: number },
  nextStrokeId: () => number,
): Sketch {
  if (!(drawing.width > 0 && drawing.height > 0) || !Array.isArray(drawing.strokes)) {
    throw new Error("the server's answer is not a sketch");
  }
  const scale = Math.min(area.width / drawing.width, area.height / drawing.height);
  const strokes: Stroke[] = drawing.strokes.map((s) => {
    const stroke: Stroke = {
      id: nextStrokeId(),
      points: s.points.map(([x, y]) => [x * scale, y * scale] as Vec2),
    };
    if (s.pressure?.length === s.points.length) stroke.pressure = s.pressure;
    if (s.t?.length === s.points.length) stroke.t = s.t;
    return stroke;
  });
  return {
    width: Math.max(1, Math.round(drawing.width * scale)),
    height: Math.max(1, Math.round(drawing.height * scale)),
    strokes,
  };
}

/** Reads a session file; throws an Error that says what is wrong. */
export function sessionFromJson(json: unknown, nextStrokeId: () => number): SessionData {
  const j = json as Record<string, unknown>;
  if (!j || typeof j !== "object" || j.format !== SESSION_FORMAT) {
    throw new Error(`not a session file (its "format" must be "${SESSION_FORMAT}")`);
  }
  const sk = j.sketch as Record<string, unknown>;
  if (!sk || typeof sk.width !== "number" || typeof sk.height !== "number" || !Array.isArray(sk.strokes)) {
    throw new Error("the session's sketch needs width, height and strokes");
  }
  if (!(sk.width > 0 && sk.height > 0)) throw new Error("the session's sketch size must be positive");
  const strokes: Stroke[] = sk.strokes.map((raw: unknown, i: number) => {
    const s = raw as Record<string, unknown>;
    if (!Array.isArray(s?.points) || s.points.length === 0) throw new Error(`sketch stroke ${i} has no points`);
    const points = s.points.map((p: unknown) => {
      if (!Array.isArray(p) || p.length !== 2 || !p.every((v) => typeof v === "number" && Number.isFinite(v))) {
        throw new Error(`sketch stroke ${i} holds a point that is not [x, y]`);
      }
      return [p[0], p[1]] as Vec2;
    });
    const stroke: Stroke = { id: nextStrokeId(), points };
    if (Array.isArray(s.pressure) && s.pressure.length === points.length) stroke.pressure = s.pressure.map(Number);
    if (Array.isArray(s.t) && s.t.length === points.length) stroke.t = s.t.map(Number);
    return stroke;
  });
  const pose = poseFromJson(j.pose);
  let reading: Reading | null = null;
  const r = j.reading as Record<string, unknown> | null;
  if (r && Array.isArray(r.strokes) && Array.isArray(r.parts)) {
    const ids = (r.strokes as number[]).map((i) => strokes[i]?.id ?? -1);
    reading = {
      strokeIds: ids,
      parts: (r.parts as unknown[]).map(String),
      joints: (r.joints as Record<string, Vec2>) ?? {},
      confidence: (r.confidence as Record<string, number>) ?? {},
      ms: Number(r.ms) || 0,
    };
  }
  const alternatives: AlternativePose[] = Array.isArray(j.alternatives)
    ? (j.alternatives as Record<string, unknown>[]).map((a) => ({
        description: String(a.description ?? ""),
        score: Number(a.score) || 0,
        pose: poseFromJson(a, pose.shape),
      }))
    : [];
  // -1: the pose was edited after choosing a reading
  const alternativeIndex = Number.isInteger(j.alternative)
    ? Math.min(Math.max(-1, j.alternative as number), alternatives.length - 1)
    : -1;
  const pins = Array.isArray(j.pins)
    ? (j.pins as unknown[]).map(String).filter((p) => (JOINT_NAMES as readonly string[]).includes(p))
    : [];
  const ref = j.reference as Record<string, unknown> | null;
  const reference =
    ref && typeof ref.image === "string" && ref.image.startsWith("data:image/")
      ? { image: ref.image, opacity: Number.isFinite(Number(ref.opacity)) ? Number(ref.opacity) : 0.4 }
      : null;
  return {
    sketch: { width: sk.width, height: sk.height, strokes },
    pose,
    reading,
    alternatives,
    alternativeIndex,
    pins,
    reference,
  };
}

function round6(v: number): number {
  return Math.round(v * 1e6) / 1e6;
}
