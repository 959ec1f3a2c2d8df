// The client of the mannequin server's HTTP API (same origin as the page):
//   POST /api/interpret   sketch JSON -> pose JSON (camera frame) + reading
//   POST /api/trace       a drawing file (PNG/JPEG scan or photo, SVG, sketch JSON) -> sketch JSON
//   POST /api/export?format=glb|bvh|json   pose JSON -> file
//   GET  /api/health
// A network failure (server stopped, connection refused) is a
// ServerUnreachable; an answer with an error status is an ApiError carrying
// the server's {"error": "..."} message (apiRequest, which study-api.ts
// uses too).

/** The sketch JSON the server reads (docs/sketch-formats.md). */
export interface SketchJson {
  width: number;
  height: number;
  strokes: { points: [number, number][]; pressure?: number[]; t?: number[] }[];
}

export interface JointJson {
  position: [number, number, number];
  image?: [number, number];
}

/** What /api/interpret answers (docs/formats.md, frame "camera"). */
export interface InterpretResponse {
  format: string;
  frame: string;
  global_orient: number[];
  body_pose: number[];
  transl?: number[];
  shape?: Record<string, number>;
  joints: Record<string, JointJson>;
  parts?: string[];
  confidence?: Record<string, number>;
  detected?: Record<string, [number, number]>;
  camera?: { scale: number; offset: [number, number] };
  alternatives?: {
    description: string;
    score: number;
    global_orient: number[];
    body_pose: number[];
    joints?: Record<string, JointJson>;
  }[];
  timing_ms?: Record<string, number>;
}

export interface HealthResponse {
  status?: string;
  model?: unknown;
  version?: unknown;
  limits?: { max_body_bytes?: unknown };
  [key: string]: unknown;
}

export type ExportFormat = "glb" | "bvh" | "json";

export class ServerUnreachable extends Error {
  constructor(cause: unknown) {
    super(`the server cannot be reached (${cause instanceof Error ? cause.message : String(cause)})`);
    this.name = "ServerUnreachable";
  }
}

export class ApiError extends Error {
  readonly status: number;
  constructor(status: number, message: string) {
    super(message);
    this.name = "ApiError";
    this.status = status;
  }
}

export function isAbort(error: unknown): boolean {
  return error instanceof DOMException && error.name === "AbortError";
}

/**
 * fetch(url, init) with the errors above: a network failure or a proxy's
 * 502/503/504 is a ServerUnreachable, another error status an ApiError with
 * the server's message; an abort or a timeout of the caller's is rethrown
 * as it is. Resolves to the response of a 2xx.
 */
export async function apiRequest(url: string, init: RequestInit): Promise<Response> {
  let response: Response;
  try {
    response = await fetch(url, init);
  } catch (error) {
    if (isAbort(error) || (error as Error)?.name === "TimeoutError") throw error;
    throw new ServerUnreachable(error);
  }
  if (!response.ok) {
    // A proxy in front of a stopped server answers 502/503/504.
    if (response.status === 502 || response.status === 503 || response.status === 504) {
      throw new ServerUnreachable(new Error(`HTTP ${response.status}`));
    }
    let message = `HTTP ${response.status}`;
    try {
      const body = (await response.json()) as { error?: unknown };
      if (typeof body.error === "string") message = body.error;
    } catch {
      // not JSON: keep the status
    }
    throw new ApiError(response.status, message);
  }
  return response;
}

export class ApiClient {
  private readonly base: string;

  constructor(base = "") {
    this.base = base.replace(/\/$/, "");
  }

  async interpret(sketch: SketchJson, signal?: AbortSignal): Promise<InterpretResponse> {
    const response = await apiRequest(`${this.base}/api/interpret`, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(sketch),
      signal,
    });
    return (await response.json()) as InterpretResponse;
  }

  /** The strokes of a drawing file, in its own pixels (y down); images are traced by the server. */
  async trace(file: Blob, signal?: AbortSignal): Promise<SketchJson> {
    const response = await apiRequest(`${this.base}/api/trace`, {
      method: "POST",
      headers: { "Content-Type": file.type || "application/octet-stream" },
      body: file,
      signal,
    });
    return (await response.json()) as SketchJson;
  }

  async exportPose(pose: object, format: ExportFormat, signal?: AbortSignal): Promise<Blob> {
    const response = await apiRequest(`${this.base}/api/export?format=${format}`, {
      method: "POST",
      headers: { "Content-Type": "application/json" },
      body: JSON.stringify(pose),
      signal,
    });
    return await response.blob();
  }

  async health(signal?: AbortSignal): Promise<HealthResponse> {
    const response = await apiRequest(`${this.base}/api/health`, { signal, cache: "no-store" });
    return (await response.json()) as HealthResponse;
  }
}
