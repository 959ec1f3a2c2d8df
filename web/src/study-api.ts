// The client of the study routes of the server (docs/study.md), answered
// when it runs with `mannequin serve --study-db FILE`:
//   GET  /api/study/plan?participant=P     the participant's tasks
//   POST /api/study/sessions                {"participant", "mode", "reference", "practice"} -> {"id"}
//   POST /api/study/sessions/{id}/events    {"seq", "events"} -> {"acked": seq}
//   POST /api/study/sessions/{id}/finish    {"pose"} -> the session's metrics
//   GET  /api/study/sessions/{id}           the session ("events": how many are stored)
// Errors as in api.ts (its apiRequest): ServerUnreachable for a network
// failure (and a proxy's 502/503/504), ApiError with the server's message
// otherwise.
import { ApiError, apiRequest, ServerUnreachable } from "./api";
import type { ShapeJson } from "./body";

export type StudyMode = "manual" | "sketch";

export interface PlanTask {
  task: number;
  mode: StudyMode;
  reference: string;
  description?: string;
  /** the reference pose JSON (mannequin-pose/1, world frame, on the floor) */
  pose: Record<string, unknown>;
  /** the participant's latest session of this task, if any */
  session: { id: number; finished: boolean } | null;
}

export interface StudyPlan {
  participant: string;
  time_limit_s: number;
  shape: ShapeJson;
  tasks: PlanTask[];
  /** ids of every reference pose */
  references: string[];
}

export interface StudyEvent {
  /** milliseconds since the task started */
  t: number;
  type: string;
  data: Record<string, unknown>;
}

export interface PoseScoreJson {
  chamfer: number;
  joint3d: number;
}

/** What /finish answers (SessionMetrics::toJson); only the fields the page shows are typed. */
export interface SessionMetricsJson {
  session?: number;
  final?: PoseScoreJson;
  canonical?: PoseScoreJson;
  prediction?: PoseScoreJson | null;
  time?: { sketching_s: number; refining_s: number; total_s: number };
  events?: number;
  interpretations?: number;
  [key: string]: unknown;
}

export interface StudySessionJson {
  id: number;
  participant: string;
  mode: StudyMode;
  reference: string;
  practice: boolean;
  finished: string | null;
  events: number;
  batches: number;
  last_seq: number;
  /** the largest stored event t, ms (servers before it answer without) */
  last_t?: number;
  metrics: SessionMetricsJson | null;
  [key: string]: unknown;
}

/** Is this failure worth trying again (the server gone or overloaded), or final? */
export function isTransient(error: unknown): boolean {
  if (error instanceof ServerUnreachable) return true;
  if (error instanceof ApiError) return error.status >= 500 || error.status === 408 || error.status === 429;
  // a timeout or an abort of ours, or anything unexpected from fetch
  return true;
}

export class StudyClient {
  private readonly base: string;

  constructor(base = "") {
    this.base = base.replace(/\/$/, "");
  }

  async plan(participant: string, signal?: AbortSignal): Promise<StudyPlan> {
    const r = await apiRequest(`${this.base}/api/study/plan?participant=${encodeURIComponent(participant)}`, {
      cache: "no-store",
      signal,
    });
    return (await r.json()) as StudyPlan;
  }

  async createSession(
    body: { participant: string; mode: StudyMode; reference: string; practice?: boolean },
    signal?: AbortSignal,
  ): Promise<{ id: number }> {
    const r = await this.post("/api/study/sessions", body, signal);
    return (await r.json()) as { id: number };
  }

  async sendEvents(
    session: number,
    seq: number,
    events: StudyEvent[],
    signal?: AbortSignal,
  ): Promise<{ acked: number; duplicate?: boolean }> {
    const r = await this.post(`/api/study/sessions/${session}/events`, { seq, events }, signal);
    return (await r.json()) as { acked: number; duplicate?: boolean };
  }

  async finish(session: number, pose: Record<string, unknown>, signal?: AbortSignal): Promise<SessionMetricsJson> {
    const r = await this.post(`/api/study/sessions/${session}/finish`, { pose }, signal);
    return (await r.json()) as SessionMetricsJson;
  }

  async session(session: number, signal?: AbortSignal): Promise<StudySessionJson> {
    const r = await apiRequest(`${this.base}/api/study/sessions/${session}`, { cache: "no-store", signal });
    return (await r.json()) as StudySessionJson;
  }

  private post(path: string, body: unknown, signal?: AbortSignal): Promise<Response> {
    return apiRequest(this.base + path, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(body),
      signal,
    });
  }
}
