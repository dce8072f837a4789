import { describe, expect, it } from 'vitest';
import { decayWeights, ensembleStep, FeatureVectorError, initialEnsembleState, scoreEnsembles } from './ensemble';
import { parseExpressionModel } from './model';
import { initialRecognizerState, recognizeStep } from './recognizer';
import { tinyModelJson } from './testModel';

describe('ensemble scoring and eq. 12–13 decay', () => {
  const model = parseExpressionModel({ ...tinyModelJson(), beta: 0.5 });

  it('scores are weighted sums of signed margins', () => {
    const { scores, margins } = scoreEnsembles(model, initialEnsembleState(model), [1, 3]);
    expect([...margins]).toEqual([-1, 1, 3]);
    expect([...scores]).toEqual([-1, 2]);
  });

  it('decays classifiers that disagree with their ensemble and keeps unit sums', () => {
    const s0 = initialEnsembleState(model);
    const before = s0.weights.slice();
    // a's SVMs: margins (2, −1) → F = 0.5 > 0, the second conflicts.
    const { state } = ensembleStep(model, s0, [2, -1]);
    expect(s0.weights).toEqual(before);
    expect(state.weights[1]).toBeCloseTo(0.5 / 0.75, 15);
    expect(state.weights[2]).toBeCloseTo(0.25 / 0.75, 15);
    expect(state.weights[1] + state.weights[2]).toBeCloseTo(1, 15);
    expect(state.weights[0]).toBe(1); // a single-SVM ensemble never conflicts with itself
  });

  it('counts a zero margin as a negative decision', () => {
    const s = decayWeights(model, initialEnsembleState(model), [0, 1, 0], [0, 0.5]);
    expect(s.weights[2]).toBeLessThan(s.weights[1]);
  });

  it('rejects NaN and wrong lengths with FeatureVectorError, leaving state usable', () => {
    const state = initialRecognizerState(model);
    expect(() => recognizeStep(model, state, [1, NaN])).toThrow(/non-finite values at index 1/);
    expect(() => recognizeStep(model, state, [1])).toThrow(FeatureVectorError);
    expect(recognizeStep(model, state, [1, 0]).output.label).toBe('neutral');
  });
});
