/**
 * The last seconds of recognition for the probability plot (seed 000 Fig. 7/8): per frame the HMM
 * posterior of every label and the decided label. A fixed-capacity ring, so a long session costs
 * nothing more than a short one.
 */

export interface HistoryEntry {
  readonly tMs: number;
  readonly posterior: Float64Array;
  readonly label: string;
}

export class ProbabilityHistory {
  private entries: HistoryEntry[] = [];
  private labelsKey = '';

  constructor(
    readonly windowMs = 10_000,
    readonly capacity = 1200,
  ) {}

  /** Add a frame; a change of label set (another model) starts the history afresh. */
  push(tMs: number, labels: readonly string[], posterior: ArrayLike<number>, label: string) {
    const key = labels.join('\u0000');
    if (key !== this.labelsKey) {
      this.labelsKey = key;
      this.entries = [];
    }
    const last = this.entries[this.entries.length - 1];
    if (last && tMs < last.tMs) this.entries = []; // the clock went back (a new source)
    this.entries.push({ tMs, posterior: Float64Array.from(posterior), label });
    const cutoff = tMs - this.windowMs;
    let drop = 0;
    while (drop < this.entries.length && (this.entries[drop].tMs < cutoff || this.entries.length - drop > this.capacity)) drop++;
    if (drop) this.entries.splice(0, drop);
  }

  clear() {
    this.entries = [];
  }

  get labels(): string[] {
    return this.labelsKey ? this.labelsKey.split('\u0000') : [];
  }

  get all(): readonly HistoryEntry[] {
    return this.entries;
  }

  /** Contiguous runs of the decided label, for the label strip under the curves. */
  segments(): { label: string; startMs: number; endMs: number }[] {
    const out: { label: string; startMs: number; endMs: number }[] = [];
    for (const e of this.entries) {
      const cur = out[out.length - 1];
      if (cur && cur.label === e.label) cur.endMs = e.tMs;
      else out.push({ label: e.label, startMs: e.tMs, endMs: e.tMs });
    }
    return out;
  }
}

/** A stable, distinguishable colour per label index (neutral grey). */
export function labelColour(index: number): string {
  if (index === 0) return '#8a8f98';
  const hues = [12, 210, 130, 45, 280, 175, 330, 95, 250, 0, 60, 300];
  const h = hues[(index - 1) % hues.length];
  const l = index > hues.length ? 40 : 55;
  return `hsl(${h} 75% ${l}%)`;
}
