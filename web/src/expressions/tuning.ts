/**
 * The performer's adjustments to a trained model, applied on top of what training chose: a
 * posterior threshold per expression ([0084]) and one stickiness factor for the HMM. The seed's
 * transition matrix ties every expression's self-transition to one value (eq. 14's four free
 * values), so stickiness is set-wide: it multiplies both "stay" weights against the "leave" ones.
 */
import type { ModelDocument } from '../api/client';

export interface ModelTuning {
  /** label → threshold in (0, 1); labels left out keep the trained value. */
  readonly thresholds: Readonly<Record<string, number>>;
  /** × on neutralStay and expressionStay; 1 = as fitted. Larger holds labels longer (less flicker, more delay). */
  readonly stickiness: number;
}

export const DEFAULT_TUNING: ModelTuning = { thresholds: {}, stickiness: 1 };
export const STICKINESS_RANGE = [0.25, 8] as const;

const clamp = (v: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, v));

/** Drop anything malformed (hand-edited storage, an older app) instead of failing. */
export function validateTuning(input: unknown): ModelTuning {
  if (!input || typeof input !== 'object') return DEFAULT_TUNING;
  const o = input as { thresholds?: unknown; stickiness?: unknown };
  const thresholds: Record<string, number> = {};
  if (o.thresholds && typeof o.thresholds === 'object') {
    for (const [k, v] of Object.entries(o.thresholds as Record<string, unknown>)) {
      if (typeof v === 'number' && Number.isFinite(v)) thresholds[k] = clamp(v, 0.05, 0.99);
    }
  }
  const s = typeof o.stickiness === 'number' && Number.isFinite(o.stickiness) ? clamp(o.stickiness, ...STICKINESS_RANGE) : 1;
  return { thresholds, stickiness: s };
}

/** The model document the worker should run: the trained one with the tuning applied (a new object). */
export function applyTuning(doc: ModelDocument, tuning: ModelTuning): ModelDocument {
  const t = validateTuning(tuning);
  const thresholds = { ...doc.hmm.thresholds };
  for (const [label, v] of Object.entries(t.thresholds)) {
    if (label in thresholds && label !== doc.labels[0]) thresholds[label] = v;
  }
  const p = doc.hmm.params;
  return {
    ...doc,
    hmm: {
      ...doc.hmm,
      thresholds,
      params: { ...p, neutralStay: p.neutralStay * t.stickiness, expressionStay: p.expressionStay * t.stickiness },
    },
  };
}

/** The threshold in effect for a label (tuned, else trained). */
export function thresholdFor(doc: ModelDocument, tuning: ModelTuning, label: string): number {
  return tuning.thresholds[label] ?? doc.hmm.thresholds[label] ?? 0.5;
}
