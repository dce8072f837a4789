import { describe, expect, it } from 'vitest';
import { initialEnsembleState, scoreEnsembles, svmInput } from './ensemble';
import { ModelFormatError, parseExpressionModel } from './model';
import { tinyModelJson } from './testModel';

type Json = Record<string, unknown>;

/** Copy of the tiny model with one field replaced (or deleted when value is undefined). */
function mutate(pathParts: (string | number)[], value: unknown): Json {
  const data = structuredClone(tinyModelJson()) as Json;
  let node = data as Record<string | number, unknown>;
  for (const p of pathParts.slice(0, -1)) node = node[p] as Record<string | number, unknown>;
  const last = pathParts[pathParts.length - 1];
  if (value === undefined) delete node[last];
  else node[last] = value;
  return data;
}

describe('parseExpressionModel', () => {
  it('loads a valid model, stacking ensembles and building the transition matrix', () => {
    const m = parseExpressionModel(tinyModelJson());
    expect(m.labels).toEqual(['neutral', 'a']);
    expect([...m.svmStart]).toEqual([0, 1, 3]);
    expect([...m.svmOwner]).toEqual([0, 1, 1]);
    expect([...m.svmW]).toEqual([-1, 0, 1, 0, 0, 1]);
    expect([...m.transition]).toEqual([0.9, 0.1, 0.5, 0.5]);
  });

  it('renormalises weights to unit sum', () => {
    const m = parseExpressionModel(mutate(['ensembles', 'a', 'weights'], [1, 3]));
    expect([...m.initialWeights.subarray(1)]).toEqual([0.25, 0.75]);
  });

  const cases: [string, (string | number)[], unknown, RegExp][] = [
    ['wrong format', ['format'], 'other', /format must be/],
    ['wrong version', ['version'], 2, /unsupported version 2/],
    ['one label', ['labels'], ['neutral'], /labels must be/],
    ['duplicate labels', ['labels'], ['neutral', 'neutral'], /labels must be/],
    ['featureCount mismatch', ['featureCount'], 3, /standardisation\.mean must be an array of 3/],
    ['zero std', ['standardisation', 'std'], [1, 0], /std must be > 0/],
    ['short w', ['ensembles', 'a', 'svms', 0, 'w'], [1], /ensembles\['a'\]\.svms\[0\]\.w must be an array of 2/],
    ['NaN bias', ['ensembles', 'a', 'svms', 1, 'b'], NaN, /ensembles\['a'\]\.svms\[1\]\.b must be a finite number/],
    ['null weight', ['ensembles', 'a', 'weights'], [0.5, null], /weights\[1\] must be a finite number/],
    ['weights length', ['ensembles', 'a', 'weights'], [1], /weights must be an array of 2/],
    ['missing ensemble', ['ensembles', 'a'], undefined, /ensembles\['a'\] must be an object/],
    ['missing threshold', ['hmm', 'thresholds'], {}, /hmm\.thresholds\['a'\] must be a finite number/],
    ['zero temperature', ['hmm', 'temperature'], 0, /temperature must be > 0/],
    ['negative transition', ['hmm', 'params', 'neutralStay'], -1, /hmm\.params/],
    ['beta 1', ['beta'], 1, /beta must be in/],
  ];
  for (const [name, p, value, message] of cases) {
    it(`rejects ${name}`, () => {
      const bad = mutate(p, value);
      expect(() => parseExpressionModel(bad)).toThrow(ModelFormatError);
      expect(() => parseExpressionModel(bad)).toThrow(message);
    });
  }

  /** The tiny model behind a transform: 4 raw features, indices 1 and 3 kept, projected on 2 rows. */
  function withTransform(extra: Json = {}): Json {
    return {
      ...tinyModelJson(),
      featureCount: 4,
      inputTransform: { selectedIndices: [1, 3], projection: { mean: [0, 0], components: [[1, 0], [0, 2]] }, ...extra },
    };
  }

  it('loads an inputTransform: standardisation on the selected features, SVMs on the projection', () => {
    const m = parseExpressionModel(withTransform());
    expect(m.featureCount).toBe(4);
    expect([...m.transform!.selected!]).toEqual([1, 3]);
    expect([...m.transform!.components!]).toEqual([1, 0, 0, 2]);
    expect(m.transform!.nOutputs).toBe(2);
    expect(m.svmInputCount).toBe(2);
    expect(parseExpressionModel(tinyModelJson()).transform).toBeNull();
    expect(parseExpressionModel({ ...tinyModelJson(), inputTransform: null }).transform).toBeNull();
    const noProjection = parseExpressionModel(withTransform({ projection: null }));
    expect(noProjection.transform!.components).toBeNull();
    expect(noProjection.svmInputCount).toBe(2);
  });

  it('applies selection, standardisation and projection before the SVMs', () => {
    const m = parseExpressionModel(withTransform());
    // x[1] = 3, x[3] = 5 → z = (3, 5) → p = (3, 10); a's SVMs: margins 3 and 10.
    const { margins } = scoreEnsembles(m, initialEnsembleState(m), [100, 3, -100, 5]);
    expect([...margins]).toEqual([-3, 3, 10]);
    expect([...svmInput(m, [0, 1, 0, 1])]).toEqual([1, 2]);
    expect(() => scoreEnsembles(m, initialEnsembleState(m), [NaN, 3, 0, 5])).toThrow(/non-finite values at index 0/);
  });

  const transformCases: [string, Json, RegExp][] = [
    ['unsorted selection', { selectedIndices: [3, 1] }, /selectedIndices\[1\] must be an integer in 0\.\.3/],
    ['selection out of range', { selectedIndices: [1, 4] }, /selectedIndices\[1\]/],
    ['empty selection', { selectedIndices: [] }, /selectedIndices must be a non-empty array/],
    ['short projection mean', { projection: { mean: [0], components: [[1, 0]] } }, /projection\.mean must be an array of 2/],
    ['short component row', { projection: { mean: [0, 0], components: [[1]] } }, /components\[0\] must be an array of 2/],
  ];
  for (const [name, extra, message] of transformCases) {
    it(`rejects an inputTransform with ${name}`, () => {
      expect(() => parseExpressionModel(withTransform(extra))).toThrow(message);
    });
  }

  it('rejects SVM weights of the raw length when a projection is present', () => {
    const bad = withTransform({ projection: { mean: [0, 0], components: [[1, 0], [0, 1], [1, 1]] } });
    expect(() => parseExpressionModel(bad)).toThrow(/svms\[0\]\.w must be an array of 3/);
  });

  it('rejects non-objects', () => {
    expect(() => parseExpressionModel(null)).toThrow(/model must be an object/);
    expect(() => parseExpressionModel([1])).toThrow(ModelFormatError);
  });
});
