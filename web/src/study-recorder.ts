// The study's event recorder: every action of the participant is appended
// to an in-page queue, and the queue goes to the server in numbered batches
// (seq 1, 2, 3, ... per session) about once a second and on flush(). A
// batch, once cut, never changes: it is sent again, with the same seq and
// the same events, until the server acknowledges it ({"acked": seq}; the
// server stores a batch sent twice once), so a transient failure (server
// restarted, network down, 5xx) loses nothing and duplicates nothing. The
// queue and the unacknowledged batches are also saved (the `save` callback,
// localStorage in the page) after every change, so a reload or a crashed
// tab resumes sending where it stopped.
import { ApiError } from "./api";
import { isTransient, type StudyClient, type StudyEvent } from "./study-api";

/** At most this many events per batch (the server allows 5000). */
export const MAX_BATCH_EVENTS = 400;
/** Cut a batch before its JSON passes this size (the server's body limit is 8 MiB). */
export const MAX_BATCH_BYTES = 1_500_000;
const SEND_TIMEOUT_MS = 20_000;
const RETRY_MIN_MS = 500;
const RETRY_MAX_MS = 8_000;

export interface Batch {
  seq: number;
  events: StudyEvent[];
}

/** Everything needed to carry on after a reload. */
export interface RecorderState {
  session: number;
  /** the seq of the next batch to cut */
  nextSeq: number;
  /** batches cut but not yet acknowledged, oldest first */
  outbox: Batch[];
  /** events not yet in a batch */
  pending: StudyEvent[];
  /** events recorded so far, and how many of them the server acknowledged */
  recorded: number;
  acked: number;
  lastAckedSeq: number;
  /** the largest t given so far (t never goes back) */
  lastT: number;
}

export interface RecorderStatus {
  recorded: number;
  acked: number;
  /** events waiting: in the queue or in unacknowledged batches */
  waiting: number;
  unackedBatches: number;
  lastAckedSeq: number;
  sending: boolean;
  /** the last failure, until a batch goes through */
  error: string | null;
  /** the failure is one the server may get over (unreachable, 5xx) */
  transient: boolean;
}

export function newRecorderState(session: number): RecorderState {
  return { session, nextSeq: 1, outbox: [], pending: [], recorded: 0, acked: 0, lastAckedSeq: 0, lastT: 0 };
}

/**
 * Brings a saved state in line with the session on the server after a
 * reload (its `last_seq`): batches the server already has are dropped from
 * the outbox (their answer was lost, or the state was saved before it came),
 * and if the saved state is older than the server's log (a save that
 * failed) the next batch follows the server's last one, so nothing is sent
 * under a number that is taken.
 */
export function reconcileWithServer(state: RecorderState, lastSeq: number): void {
  const stored = state.outbox.filter((b) => b.seq <= lastSeq);
  state.outbox = state.outbox.filter((b) => b.seq > lastSeq);
  state.acked += stored.reduce((n, b) => n + b.events.length, 0);
  state.lastAckedSeq = Math.max(state.lastAckedSeq, lastSeq);
  if (state.nextSeq <= lastSeq) state.nextSeq = lastSeq + 1;
}

export interface RecorderOptions {
  /** the task's start, ms since the epoch: event t are measured from it */
  startedAt: number;
  save(state: RecorderState): void;
  onStatus?(status: RecorderStatus): void;
  intervalMs?: number;
}

function epochNow(): number {
  return performance.timeOrigin + performance.now();
}

export class StudyRecorder {
  private readonly client: StudyClient;
  private readonly state: RecorderState;
  private readonly options: RecorderOptions;
  private timer = 0;
  private retryTimer = 0;
  private sending = false;
  private retryAt = 0;
  private failures = 0;
  private error: string | null = null;
  private transient = true;
  private force = false;
  private stopped = true;
  private waiters: { resolve: () => void; reject: (e: Error) => void }[] = [];

  constructor(client: StudyClient, state: RecorderState, options: RecorderOptions) {
    this.client = client;
    this.state = state;
    this.options = options;
  }

  get session(): number {
    return this.state.session;
  }

  /** ms since the task started, never less than the last one given. */
  now(): number {
    const t = Math.max(this.state.lastT, Math.round((epochNow() - this.options.startedAt) * 10) / 10);
    this.state.lastT = Math.max(0, t);
    return this.state.lastT;
  }

  /** Appends an event; it goes out with the next batch. */
  record(type: string, data: Record<string, unknown> = {}, t = this.now()): StudyEvent {
    const event: StudyEvent = { t, type, data };
    this.state.pending.push(event);
    this.state.recorded++;
    this.save();
    this.notify();
    return event;
  }

  start(): void {
    if (!this.stopped) return;
    this.stopped = false;
    this.timer = window.setInterval(() => this.pump(), this.options.intervalMs ?? 1000);
    this.pump();
  }

  /** Stops sending (what is left stays saved, for a later start()). */
  stop(): void {
    this.stopped = true;
    clearInterval(this.timer);
    clearTimeout(this.retryTimer);
    this.timer = 0;
  }

  /**
   * Sends everything recorded so far and resolves when the server has
   * acknowledged it all. Waits through transient failures (retrying);
   * rejects on a final one (the server refused a batch), which a later
   * flush() tries again.
   */
  flush(): Promise<void> {
    this.force = true;
    const done = new Promise<void>((resolve, reject) => this.waiters.push({ resolve, reject }));
    if (this.stopped) this.start();
    this.retryAt = 0;
    this.pump();
    this.settle();
    return done;
  }

  /** Sends now instead of at the next tick or retry (the "Retry" button). */
  retryNow(): void {
    this.retryAt = 0;
    this.pump();
  }

  get status(): RecorderStatus {
    const waiting = this.state.pending.length + this.state.outbox.reduce((n, b) => n + b.events.length, 0);
    return {
      recorded: this.state.recorded,
      acked: this.state.acked,
      waiting,
      unackedBatches: this.state.outbox.length,
      lastAckedSeq: this.state.lastAckedSeq,
      sending: this.sending,
      error: this.error,
      transient: this.transient,
    };
  }

  // ---- sending ----------------------------------------------------------

  /** Takes the queue's first events (within the limits) as the next batch. */
  private cut(): void {
    const pending = this.state.pending;
    if (pending.length === 0) return;
    let bytes = 40;
    let n = 0;
    while (n < pending.length && n < MAX_BATCH_EVENTS) {
      const size = JSON.stringify(pending[n]).length + 1;
      if (n > 0 && bytes + size > MAX_BATCH_BYTES) break;
      bytes += size;
      n++;
    }
    this.state.outbox.push({ seq: this.state.nextSeq++, events: pending.splice(0, n) });
    this.save();
  }

  private pump(): void {
    if (this.sending || this.stopped) return;
    if (this.state.outbox.length === 0) {
      if (this.state.pending.length === 0) {
        this.force = false;
        this.settle();
        return;
      }
      this.cut();
    }
    if (this.retryAt === Infinity) return; // refused: until retryNow() or flush()
    const wait = this.retryAt - Date.now();
    if (wait > 0) {
      clearTimeout(this.retryTimer);
      this.retryTimer = window.setTimeout(() => this.pump(), wait);
      return;
    }
    void this.send(this.state.outbox[0]);
  }

  private async send(batch: Batch): Promise<void> {
    this.sending = true;
    this.notify();
    try {
      const answer = await this.client.sendEvents(
        this.state.session,
        batch.seq,
        batch.events,
        AbortSignal.timeout(SEND_TIMEOUT_MS),
      );
      if (answer.acked !== batch.seq) {
        throw new ApiError(500, `the server acknowledged batch ${answer.acked} for batch ${batch.seq}`);
      }
      if (this.state.outbox[0] === batch) this.state.outbox.shift();
      this.state.acked += batch.events.length;
      this.state.lastAckedSeq = Math.max(this.state.lastAckedSeq, batch.seq);
      this.failures = 0;
      this.error = null;
      this.transient = true;
      this.retryAt = 0;
      this.save();
    } catch (error) {
      this.failures++;
      this.transient = isTransient(error);
      this.error = (error as Error).message || String(error);
      if (this.transient) {
        this.retryAt = Date.now() + Math.min(RETRY_MAX_MS, RETRY_MIN_MS * 2 ** (this.failures - 1));
      } else {
        // Refused (4xx): the same batch would be refused again. Wait for
        // retryNow() or flush() (docs/study.md: log it, do not loop).
        this.retryAt = Infinity;
        console.warn(`study: the server refused batch ${batch.seq}: ${this.error}`);
        this.rejectWaiters(new Error(`the server refused events: ${this.error}`));
      }
    } finally {
      this.sending = false;
      this.notify();
    }
    // Straight on with the rest when flushing, or when batches are waiting.
    if (this.state.outbox.length > 0 || (this.force && this.state.pending.length > 0)) this.pump();
    else this.settle();
  }

  private settle(): void {
    if (this.state.outbox.length > 0 || this.state.pending.length > 0 || this.sending) return;
    const waiters = this.waiters;
    this.waiters = [];
    for (const w of waiters) w.resolve();
  }

  private rejectWaiters(error: Error): void {
    const waiters = this.waiters;
    this.waiters = [];
    for (const w of waiters) w.reject(error);
  }

  private save(): void {
    this.options.save(this.state);
  }

  private notify(): void {
    this.options.onStatus?.(this.status);
  }
}
