import { describe, expect, it } from 'vitest';
import type { ModelDocument } from '../api/client';
import { applyTuning, DEFAULT_TUNING, thresholdFor, validateTuning } from './tuning';

const doc = {
  format: 'mimic.expression-model',
  version: 1,
  labels: ['neutral', 'smile', 'wink'],
  featureSchema: 'v1:eq5',
  featureCount: 10,
  standardisation: { mean: [], std: [] },
  ensembles: {},
  hmm: { params: { neutralStay: 10, neutralLeave: 1, expressionStay: 5, expressionSwitch: 0.5 }, thresholds: { neutral: 0, smile: 0.5, wink: 0.5 }, temperature: 0.5 },
  beta: 0.01,
} as unknown as ModelDocument;

describe('applyTuning', () => {
  it('leaves the trained model as it is with the default tuning', () => {
    expect(applyTuning(doc, DEFAULT_TUNING)).toEqual(doc);
  });
  it('overrides thresholds of known expressions only, never neutral, without mutating the trained model', () => {
    const t = applyTuning(doc, { thresholds: { smile: 0.8, neutral: 0.9, ghost: 0.3 }, stickiness: 1 });
    expect(t.hmm.thresholds).toEqual({ neutral: 0, smile: 0.8, wink: 0.5 });
    expect(doc.hmm.thresholds.smile).toBe(0.5);
  });
  it('stickiness scales both stay weights against the leave weights', () => {
    const t = applyTuning(doc, { thresholds: {}, stickiness: 2 });
    expect(t.hmm.params).toEqual({ neutralStay: 20, neutralLeave: 1, expressionStay: 10, expressionSwitch: 0.5 });
  });
  it('thresholdFor prefers the tuned value', () => {
    expect(thresholdFor(doc, { thresholds: { wink: 0.7 }, stickiness: 1 }, 'wink')).toBe(0.7);
    expect(thresholdFor(doc, DEFAULT_TUNING, 'smile')).toBe(0.5);
  });
});

it('validateTuning clamps and drops malformed stored values', () => {
  expect(validateTuning({ thresholds: { a: 2, b: 'x', c: 0.3 }, stickiness: 100 })).toEqual({ thresholds: { a: 0.99, c: 0.3 }, stickiness: 8 });
  expect(validateTuning('garbage')).toEqual(DEFAULT_TUNING);
});
