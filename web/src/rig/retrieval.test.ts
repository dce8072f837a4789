/** The TypeScript port of DeepExpr's retrieval agrees with the Python reference on tests/vectors/retrieval.v1.json. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { canonicalDistribution, deepexprDistances, expressionDistribution, geometricDistance, geometryScale, jsDistance, normalisedRank, relativeGeometry, scaledGeometry } from './retrieval';

interface Face {
  features: number[];
  eq5: number[];
  neutral: number[];
}
interface Case {
  name: string;
  query: Face;
  database: (Face & { relevant: boolean })[];
  expect: {
    distributionQuery: number[];
    js: number[];
    relativeQuery: number[];
    geometric: number[];
    geometryScale: number[];
    scaledGeometric: number[];
    runs: { alpha: number; beta: number; distances: number[]; score: number }[];
  };
}
const VECTORS = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/retrieval.v1.json'), 'utf8')) as {
  format: string;
  version: number;
  tolerance: { abs: number; rel: number };
  cases: Case[];
  canonicalDistributions: { name: string; labels: string[]; posterior: number[]; expect: number[] }[];
};
const close = (actual: ArrayLike<number>, expected: readonly number[], what: string) => {
  expect(actual.length, what).toBe(expected.length);
  const { abs, rel } = VECTORS.tolerance;
  for (let i = 0; i < expected.length; i++) {
    expect(Math.abs(actual[i] - expected[i]), `${what}[${i}]: ${actual[i]} vs ${expected[i]}`).toBeLessThanOrEqual(abs + rel * Math.abs(expected[i]));
  }
};

describe('the app\'s expression as a canonical distribution (tests/vectors/retrieval.v1.json)', () => {
  for (const c of VECTORS.canonicalDistributions) {
    it(c.name, () => close(canonicalDistribution(c.labels, c.posterior), c.expect, c.name));
  }
  it('refuses a posterior that does not match its labels', () => {
    expect(() => canonicalDistribution(['joy', 'neutral'], [1])).toThrow(/1 posterior values for 2 labels/);
  });
});

describe('retrieval vectors (tests/vectors/retrieval.v1.json)', () => {
  it('is the version this port reads', () => {
    expect(VECTORS.format).toBe('mimic.retrieval-vectors');
    expect(VECTORS.version).toBe(1);
    expect(VECTORS.cases.length).toBeGreaterThanOrEqual(4);
  });

  for (const c of VECTORS.cases) {
    it(c.name, () => {
      const qp = expressionDistribution(c.query.features);
      const qg = relativeGeometry(c.query.eq5, c.query.neutral);
      const dp = c.database.map((e) => expressionDistribution(e.features));
      const dg = c.database.map((e) => relativeGeometry(e.eq5, e.neutral));
      close(qp, c.expect.distributionQuery, 'distribution');
      close(dp.map((p) => jsDistance(qp, p)), c.expect.js, 'js');
      close(qg, c.expect.relativeQuery, 'relative geometry');
      close(dg.map((g) => geometricDistance(qg, g)), c.expect.geometric, 'geometric');
      const scale = geometryScale(dg);
      close(scale, c.expect.geometryScale, 'geometry scale');
      close(dg.map((g) => geometricDistance(scaledGeometry(qg, scale), scaledGeometry(g, scale))), c.expect.scaledGeometric, 'scaled geometric');
      for (const run of c.expect.runs) {
        const d = deepexprDistances(qp, qg, dp, dg, run.alpha, run.beta);
        close(d, run.distances, `φ α=${run.alpha} β=${run.beta}`);
        close([normalisedRank(d, c.database.map((e) => e.relevant))], [run.score], `score α=${run.alpha} β=${run.beta}`);
      }
    });
  }

  it('refuses a score it cannot measure, saying why', () => {
    expect(() => normalisedRank([0.1, 0.2], [false, false])).toThrow(/no relevant entry/);
    expect(() => normalisedRank([0.1, 0.2], [true])).toThrow(/2 distances but 1 relevance flags/);
    expect(() => jsDistance([1], [0.5, 0.5])).toThrow(/differ in length/);
  });
});
