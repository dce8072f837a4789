/**
 * Value-by-value parity with the Python reference: tests/vectors/classify.v1.json, written by
 * `python -m recognition.vectors_classify` (see that module for the layout). Tolerance is read
 * from the file, so both languages hold to the same bar.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { FeatureVectorError } from './ensemble';
import { parseExpressionModel } from './model';
import { initialRecognizerState, recognizeStep } from './recognizer';

const REPO_ROOT = path.resolve(import.meta.dirname, '..', '..', '..');
const VECTORS = path.join(REPO_ROOT, 'tests', 'vectors', 'classify.v1.json');
const REGENERATE = 'regenerate with `.venv/bin/python -m recognition.vectors_classify` (Python is the reference)';

type Step =
  | { scores: number[]; weights: Record<string, number[]>; posterior: number[]; label: string }
  | { error: string };
interface Case {
  name: string;
  model: string;
  frames: (number | null)[][];
  steps: Step[];
}
interface Vectors {
  format: string;
  version: number;
  tolerance: { abs: number; rel: number };
  models: Record<string, unknown>;
  cases: Case[];
}

const doc = JSON.parse(readFileSync(VECTORS, 'utf8')) as Vectors;

function expectClose(actual: ArrayLike<number>, expected: number[], where: string) {
  const { abs, rel } = doc.tolerance;
  expect(actual.length, `${where}: length; ${REGENERATE}`).toBe(expected.length);
  for (let i = 0; i < expected.length; i++) {
    const diff = Math.abs(actual[i] - expected[i]);
    if (!(diff <= abs + rel * Math.abs(expected[i]))) {
      expect.fail(`${where}[${i}]: got ${actual[i]}, expected ${expected[i]} (tolerance abs ${abs} rel ${rel}); ${REGENERATE}`);
    }
  }
}

describe('classify parity with tests/vectors/classify.v1.json', () => {
  it('is a version-1 classify vectors file', () => {
    expect(doc.format).toBe('mimic.classify-vectors');
    expect(doc.version, REGENERATE).toBe(1);
    expect(doc.cases.length).toBeGreaterThanOrEqual(5);
  });

  it('covers a model with region selection and a PCA projection (inputTransform)', () => {
    const withTransform = doc.cases.filter((c) => {
      const m = parseExpressionModel(doc.models[c.model]);
      return m.transform?.selected && m.transform.components && m.transform.nSelected < m.featureCount;
    });
    expect(withTransform.length, REGENERATE).toBeGreaterThanOrEqual(1);
    const m = parseExpressionModel(doc.models[withTransform[0].model]);
    expect(m.svmInputCount).toBe(m.transform!.nOutputs);
    expect(m.mean.length).toBe(m.transform!.nSelected);
  });

  for (const c of doc.cases) {
    it(`matches case "${c.name}" at every step`, () => {
      const model = parseExpressionModel(doc.models[c.model]);
      let state = initialRecognizerState(model);
      c.steps.forEach((exp, i) => {
        const x = c.frames[i].map((v) => (v === null ? NaN : v));
        const where = `${c.name} step ${i}`;
        if ('error' in exp) {
          expect(() => recognizeStep(model, state, x), where).toThrow(FeatureVectorError);
          expect(() => recognizeStep(model, state, x), where).toThrow(exp.error);
          return; // state unchanged: the next step continues from before the rejected frame
        }
        const r = recognizeStep(model, state, x);
        state = r.state;
        expectClose(r.output.scores, exp.scores, `${where} scores`);
        expectClose(r.output.posterior, exp.posterior, `${where} posterior`);
        model.labels.forEach((label, li) => {
          const w = state.ensemble.weights.subarray(model.svmStart[li], model.svmStart[li + 1]);
          expectClose(w, exp.weights[label], `${where} weights[${label}]`);
        });
        expect(r.output.label, `${where} label; ${REGENERATE}`).toBe(exp.label);
      });
    });
  }
});
