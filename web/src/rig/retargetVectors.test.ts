/**
 * The browser's retrieval over a real pack agrees with the Python reference on
 * tests/vectors/retarget.v1.json (python -m training.characters.ship vectors): pip's first 50
 * entries, other characters' entries as queries, the best entry and its φ with geometry in units
 * of the pack's geometryScale.
 */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { buildPack } from '../testing/retargetPack';
import { createRetriever, retrieve } from './retarget';
import { parseRetargetPack } from './retargetPack';

interface Expect {
  best: number;
  bestIndex: number;
  phi: number;
}
const V = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/retarget.v1.json'), 'utf8')) as {
  format: string;
  version: number;
  pack: { character: string; geometryScale: number[] };
  database: { index: number; expression: number[]; geometry: number[] }[];
  cases: { name: string; query: { expression: number[]; geometry: number[] }; alpha: number; beta: number; expectScaled: Expect }[];
};

describe('retarget vectors (tests/vectors/retarget.v1.json)', () => {
  it('is the version this port reads', () => {
    expect(V.format).toBe('mimic.retarget-vectors');
    expect(V.version).toBe(1);
    expect(V.cases.length).toBeGreaterThanOrEqual(5);
  });

  // Every vector entry is a candidate (labelled by construction): the reference searches all 50.
  const entries = V.database.map((e) => ({ expression: e.expression, geometry: e.geometry, controls: [0], label: 'neutral' as const }));
  for (const c of V.cases) {
    it(c.name, () => {
      const { meta, binary } = buildPack(V.pack.character, entries, { alpha: c.alpha, beta: c.beta, geometryScale: V.pack.geometryScale });
      const r = createRetriever(parseRetargetPack(meta, binary));
      const got = retrieve(r, c.query.expression, c.query.geometry, c.alpha, c.beta);
      expect(got.entry).toBe(c.expectScaled.best);
      // Float32 storage of the pack: φ to 5 decimals.
      expect(got.phi).toBeCloseTo(c.expectScaled.phi, 5);
    });
  }
});
