import { describe, expect, it } from 'vitest';
import { DATABASE_VERSION, planDatabase } from '../../characters/database/plan';
import { PIP_RIG } from '../../characters/mesh/stylised/rigs';
import type { RetargetPack, RetargetPackMeta } from '../../rig/retargetPack';
import { packEntries, planMismatch, storedFor } from './reviewData';

const DB = { seed: 3, count: 30, planVersion: DATABASE_VERSION };

/** A pack of every third entry of a small Pip database, controls as the plan makes them. */
function fakePack(database = DB): RetargetPack {
  const plans = planDatabase(PIP_RIG, database);
  const index = Uint16Array.from(plans.filter((p) => p.index % 3 === 0).map((p) => p.index));
  const n = PIP_RIG.controlNames.length;
  const controls = new Uint8Array(index.length * n);
  index.forEach((e, i) => plans[e].controls.forEach((v, c) => (controls[i * n + c] = Math.round(v * 255))));
  const meta = { character: 'pip', database } as unknown as RetargetPackMeta;
  return {
    meta, count: index.length, featureDim: 1, geometryDim: 1, controlCount: n, index, controls,
    expression: new Float32Array(index.length), geometry: new Float32Array(index.length),
    label: Uint8Array.from(index, (_, i) => i % 7), labelSource: Uint8Array.from(index, (_, i) => i % 3),
  };
}

describe('review data', () => {
  it("reads each pack entry's database index, label and source", () => {
    const entries = packEntries(fakePack());
    expect(entries.slice(0, 3)).toEqual([
      { entry: 0, packLabel: 'neutral', packSource: 'construction' },
      { entry: 3, packLabel: 'anger', packSource: 'network' },
      { entry: 6, packLabel: 'disgust', packSource: 'user' },
    ]);
  });

  it('accepts a pack the plan reproduces and says why it does not otherwise', () => {
    const pack = fakePack();
    const plans = planDatabase(PIP_RIG, DB);
    expect(planMismatch(pack, plans)).toBeNull();
    expect(planMismatch(pack, plans, DATABASE_VERSION + 1)).toMatch(/plan version 1; this app plans version 2.*python -m training.characters.ship/);
    expect(planMismatch(pack, planDatabase(PIP_RIG, { ...DB, seed: 4 }))).toMatch(/no longer makes the poses of pip's pack \(\d+ of 10 entries differ\)/);
    expect(planMismatch(pack, plans.slice(0, 10))).toMatch(/names entry 12, past its database's 30 entries/);
  });

  it('applies stored relabels of this database only, and says so otherwise', () => {
    expect(storedFor({ database: null, relabels: {} }, DB)).toEqual({ relabels: {}, note: null });
    expect(storedFor({ database: DB, relabels: { 3: 'joy' } }, DB)).toEqual({ relabels: { 3: 'joy' }, note: null });
    const other = storedFor({ database: { ...DB, count: 4000 }, relabels: { 3: 'joy', 9: 'fear' } }, DB);
    expect(other.relabels).toEqual({});
    expect(other.note).toMatch(/^2 stored relabels name another database \(seed 3, 4000 entries.*not applied, and saving replaces them/);
  });
});
