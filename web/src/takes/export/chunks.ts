/**
 * Cooperative chunking for exports: long loops call `pace.step(done)` and it yields to the event
 * loop once the current slice has run for BUDGET_MS, so a 60 s take never blocks the page (the
 * issue's bar is 100 ms; slices stay near 40 ms). It also reports progress, honours cancellation
 * and keeps the longest slice it measured for the benchmark.
 */

/** Time a slice may run before yielding, ms (the bar is 100 ms per task). */
export const BUDGET_MS = 30;

export interface ExportHooks {
  /** Progress in [0, 1], at most a few dozen times a second. */
  readonly onProgress?: (fraction: number) => void;
  readonly signal?: AbortSignal;
}

/** Thrown when the caller cancelled; `name` is 'AbortError' like fetch's. */
export class ExportCancelled extends Error {
  override readonly name = 'AbortError';
  constructor() {
    super('export cancelled');
  }
}

const now = () => (typeof performance !== 'undefined' ? performance.now() : Date.now());

/** Yield to the event loop (input, rendering and timers run in between). */
export function yieldToEventLoop(): Promise<void> {
  const s = (globalThis as { scheduler?: { yield?: () => Promise<void> } }).scheduler;
  if (s?.yield) return s.yield();
  return new Promise((resolve) => setTimeout(resolve, 0));
}

export class Pace {
  private sliceStart = now();
  private lastProgress = -1;
  /** Longest slice between two yields, ms (the main-thread blocking the export caused). */
  longestSliceMs = 0;

  constructor(
    private readonly hooks: ExportHooks = {},
    /** This phase's share of the whole export's progress: [from, to]. */
    private range: readonly [number, number] = [0, 1],
  ) {}

  /** Report progress of the current phase (0..1 of the phase) and yield if the slice is used up. */
  async step(fraction: number): Promise<void> {
    this.throwIfCancelled();
    const t = now();
    const p = this.range[0] + (this.range[1] - this.range[0]) * Math.min(1, Math.max(0, fraction));
    if (p - this.lastProgress >= 0.005 || p === 1) {
      this.lastProgress = p;
      this.hooks.onProgress?.(p);
    }
    if (t - this.sliceStart >= BUDGET_MS) await this.yield();
  }

  /** Yield now (before a step known to be long, e.g. an encoder flush). */
  async yield(): Promise<void> {
    this.longestSliceMs = Math.max(this.longestSliceMs, now() - this.sliceStart);
    await yieldToEventLoop();
    this.throwIfCancelled();
    this.sliceStart = now();
  }

  /**
   * Await browser work that runs elsewhere (image decode, PNG encode, the video encoder): the
   * event loop runs meanwhile, so the current slice ends here and a new one starts after.
   */
  async wait<T>(work: Promise<T>): Promise<T> {
    this.longestSliceMs = Math.max(this.longestSliceMs, now() - this.sliceStart);
    try {
      return await work;
    } finally {
      this.sliceStart = now();
    }
  }

  /** Move on to the next phase of the export, taking [from, to] of the total progress. */
  phase(from: number, to: number): void {
    this.range = [from, to];
  }

  /** True once the slice has used its budget (for loops that await something else in between). */
  get due(): boolean {
    return now() - this.sliceStart >= BUDGET_MS;
  }

  throwIfCancelled(): void {
    if (this.hooks.signal?.aborted) throw new ExportCancelled();
  }

  /** Close the last slice (so longestSliceMs includes it). */
  finish(): void {
    this.longestSliceMs = Math.max(this.longestSliceMs, now() - this.sliceStart);
    this.hooks.onProgress?.(this.range[1]);
  }
}
