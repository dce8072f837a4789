/** The light rig regressor agrees with training/characters/regressor.py on tests/vectors/regressor.v1.json, and refuses files that do not fit. */
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { checkRegressorMeta, parseRegressor, regress, regressorInputs, RigRegressorError, type RigRegressorMeta } from './regressor';
import { relativeGeometry, scaledGeometry } from './retrieval';

interface Case {
  eq5: number[];
  neutral: number[];
  expression: number[] | null;
  inputs: number[];
  controls: number[];
}
const VECTORS = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/regressor.v1.json'), 'utf8')) as {
  meta: RigRegressorMeta;
  geometryScale: number[];
  weightsBase64: string;
  cases: Case[];
};
const weights = () => {
  const b = Buffer.from(VECTORS.weightsBase64, 'base64');
  return b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
};

describe('regressor.v1.json', () => {
  const regressor = parseRegressor(checkRegressorMeta(VECTORS.meta, VECTORS.meta.controlNames), weights(), VECTORS.meta.pack.binarySha256);
  it.each(VECTORS.cases.map((c, i) => [i, c] as const))('case %i: the same inputs and controls', (_i, c) => {
    const query = scaledGeometry(relativeGeometry(c.eq5, c.neutral), VECTORS.geometryScale);
    const x = regressorInputs(query, c.expression);
    x.forEach((v, k) => expect(v).toBeCloseTo(c.inputs[k], 5));
    const y = regress(regressor, x);
    expect(y.length).toBe(c.controls.length);
    y.forEach((v, k) => expect(Math.abs(v - c.controls[k])).toBeLessThan(1e-5));
  });
});

describe('files that do not fit', () => {
  const meta = VECTORS.meta;
  it('a regressor for other controls, another pack or a cut-off binary is refused with what to do', () => {
    expect(() => checkRegressorMeta(meta, ['jawDrop'])).toThrow(/trained for other controls .* npm run rig:train/);
    expect(() => parseRegressor(meta, weights(), 'f'.repeat(64))).toThrow(/another expression database/);
    expect(() => parseRegressor(meta, weights().slice(0, 100))).toThrow(RigRegressorError);
    expect(() => checkRegressorMeta({ ...meta, version: 9 })).toThrow(/version 9/);
    expect(() => checkRegressorMeta({ ...meta, layers: [{ ...meta.layers[0], activation: 'tanh' }, ...meta.layers.slice(1)] })).toThrow(/activation/);
    expect(() => checkRegressorMeta(null)).toThrow(/JSON object/);
  });
  it('a binary with a value that is not a number is refused', () => {
    const bad = weights().slice(0);
    new Float32Array(bad)[3] = Number.NaN;
    expect(() => parseRegressor(meta, bad)).toThrow(/not a number/);
  });
});
