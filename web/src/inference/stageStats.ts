/**
 * Rolling per-stage timing statistics (median, 95th percentile) and throughput, for the on-page
 * stats panel and the benchmark. Fixed-size ring buffers: recording a sample never allocates.
 */

export interface StageSummary {
  readonly stage: string;
  readonly count: number;
  readonly medianMs: number;
  readonly p95Ms: number;
}

/** Percentile by nearest rank over a copy (the input is not reordered). */
export function percentile(values: ArrayLike<number>, p: number): number {
  const n = values.length;
  if (n === 0) return Number.NaN;
  const sorted = Float64Array.from(values).sort();
  const rank = Math.min(n - 1, Math.max(0, Math.ceil((p / 100) * n) - 1));
  return sorted[rank];
}

class Ring {
  private readonly buf: Float64Array;
  private n = 0;
  private head = 0;
  constructor(capacity: number) {
    this.buf = new Float64Array(capacity);
  }
  push(v: number) {
    this.buf[this.head] = v;
    this.head = (this.head + 1) % this.buf.length;
    if (this.n < this.buf.length) this.n++;
  }
  values(): Float64Array {
    return this.n === this.buf.length ? this.buf.slice() : this.buf.slice(0, this.n);
  }
  get size() {
    return this.n;
  }
  clear() {
    this.n = 0;
    this.head = 0;
  }
}

export class StageStats {
  private readonly rings = new Map<string, Ring>();
  private readonly frameTimes: Ring;

  constructor(private readonly capacity = 600) {
    this.frameTimes = new Ring(capacity);
  }

  /** Record one duration for a stage, milliseconds. Non-finite values are ignored. */
  record(stage: string, ms: number | undefined) {
    if (ms === undefined || !Number.isFinite(ms)) return;
    let r = this.rings.get(stage);
    if (!r) {
      r = new Ring(this.capacity);
      this.rings.set(stage, r);
    }
    r.push(ms);
  }

  /** Record the wall-clock arrival of a processed frame, milliseconds (for frames per second). */
  frameDone(nowMs: number) {
    this.frameTimes.push(nowMs);
  }

  /** Processed frames per second over the recorded window. */
  fps(): number {
    const t = this.frameTimes.values();
    if (t.length < 2) return 0;
    const span = t.reduce((a, b) => Math.max(a, b), -Infinity) - t.reduce((a, b) => Math.min(a, b), Infinity);
    return span > 0 ? ((t.length - 1) * 1000) / span : 0;
  }

  summary(): StageSummary[] {
    return [...this.rings.entries()].map(([stage, r]) => {
      const v = r.values();
      return { stage, count: v.length, medianMs: percentile(v, 50), p95Ms: percentile(v, 95) };
    });
  }

  clear() {
    this.rings.clear();
    this.frameTimes.clear();
  }
}
