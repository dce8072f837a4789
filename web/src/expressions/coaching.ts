/**
 * Coaching after training: from the cross-validated confusion the training stores in the model
 * (trainedWith.cvConfusion, rows = performed, columns = recognised, frame counts), which
 * expressions get mistaken for which, and which ones to record again.
 */

export interface Confusion {
  readonly labels: readonly string[];
  /** counts[true][predicted]. */
  readonly counts: readonly (readonly number[])[];
}

export interface CoachingAdvice {
  readonly label: string;
  /** Share of its held-out frames recognised as itself. */
  readonly recall: number;
  /** The label it is most often taken for, and how often (share of its frames). */
  readonly confusedWith: { readonly label: string; readonly share: number } | null;
  readonly weak: boolean;
  readonly message: string;
}

/** Below this cross-validated recall an expression is called weak. */
export const WEAK_RECALL = 0.8;

/** The confusion stored with a model, or null when the model has none (or it is malformed). */
export function confusionOf(doc: { labels: readonly string[]; trainedWith?: Record<string, unknown> }): Confusion | null {
  const m = doc.trainedWith?.cvConfusion;
  const n = doc.labels.length;
  if (!Array.isArray(m) || m.length !== n) return null;
  for (const row of m) {
    if (!Array.isArray(row) || row.length !== n || !row.every((v) => typeof v === 'number' && Number.isFinite(v) && v >= 0)) return null;
  }
  return { labels: doc.labels, counts: m as number[][] };
}

/** Per expression: recall, its worst confusion, and what to do about it. */
export function coach(c: Confusion): CoachingAdvice[] {
  return c.labels.map((label, i) => {
    const row = c.counts[i];
    const total = row.reduce((a, b) => a + b, 0);
    const recall = total > 0 ? row[i] / total : 0;
    let worst = -1;
    for (let j = 0; j < row.length; j++) if (j !== i && row[j] > 0 && (worst < 0 || row[j] > row[worst])) worst = j;
    const confusedWith = worst >= 0 ? { label: c.labels[worst], share: total > 0 ? row[worst] / total : 0 } : null;
    const weak = total === 0 || recall < WEAK_RECALL;
    const pct = (v: number) => `${Math.round(v * 100)}%`;
    let message: string;
    if (total === 0) message = 'No held-out frames: record more of it.';
    else if (!weak) message = `Recognised ${pct(recall)} of the time.`;
    else if (confusedWith) {
      message =
        `Recognised only ${pct(recall)}; taken for "${confusedWith.label}" ${pct(confusedWith.share)} of the time. ` +
        `Record it again, more distinct from "${confusedWith.label}" (exaggerate it), or record a longer take.`;
    } else message = `Recognised only ${pct(recall)}: record it again.`;
    return { label, recall, confusedWith, weak, message };
  });
}
