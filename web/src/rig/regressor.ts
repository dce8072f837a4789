/**
 * A character's light rig regressor (seed 002 §3.3; docs/formats/rig-regressor.md, trained by
 * `npm run rig:train`): retrieval's own inputs — the query geometry (eq. 5 relative to the
 * performer's neutral, in units of the pack's spread) and the decided expression over the seven
 * canonical expressions — through three dense layers (ReLU, ReLU, sigmoid) to the character's
 * controls. The port of training/characters/regressor.py `forward`, checked on
 * tests/vectors/regressor.v1.json. Pure: the caller fetches the two files.
 *
 * Float32 weights like the reference (sums in double: within 1e-5 of it); a forward pass is ~6k
 * multiply-adds (17·64 + 64·64 + 64·C).
 */
import { CANONICAL_LABELS } from '../classify/canonicalLabels';

export const RIG_REGRESSOR_FORMAT = 'mimic.rig-regressor';
export const RIG_REGRESSOR_VERSION = 1;
const GEOMETRY_DIM = 10;

export interface RigRegressorMeta {
  readonly format: string;
  readonly version: number;
  readonly character: string;
  readonly variant: 'light';
  readonly controlNames: readonly string[];
  readonly inputs: { readonly expression: readonly string[] };
  readonly inputDim: number;
  readonly layers: readonly { readonly in: number; readonly out: number; readonly activation: 'relu' | 'sigmoid' }[];
  /** The pack it was trained against: its binary's sha256. */
  readonly pack: { readonly file: string; readonly binarySha256: string };
  readonly binary: { readonly file: string; readonly sha256: string; readonly bytes: number };
}

export interface DenseLayer {
  readonly inputs: number;
  readonly outputs: number;
  /** outputs × inputs, row-major. */
  readonly weights: Float32Array;
  readonly bias: Float32Array;
  readonly relu: boolean;
}

export interface RigRegressor {
  readonly meta: RigRegressorMeta;
  readonly layers: readonly DenseLayer[];
}

export class RigRegressorError extends Error {}

const again = 'train it again with npm run rig:train';

/** The regressor's JSON, checked against the rig it will drive; throws RigRegressorError saying what is wrong. */
export function checkRegressorMeta(json: unknown, controlNames?: readonly string[]): RigRegressorMeta {
  const m = json as Partial<RigRegressorMeta> | null;
  if (!m || typeof m !== 'object') throw new RigRegressorError(`a rig regressor is a JSON object; ${again}`);
  if (m.format !== RIG_REGRESSOR_FORMAT) throw new RigRegressorError(`not a rig regressor (format ${JSON.stringify(m.format)}); ${again}`);
  if (m.version !== RIG_REGRESSOR_VERSION) throw new RigRegressorError(`rig regressor version ${m.version} is not ${RIG_REGRESSOR_VERSION}, the one this app reads; ${again}`);
  if (!Array.isArray(m.controlNames) || !m.controlNames.length) throw new RigRegressorError(`the regressor names no controls; ${again}`);
  if (controlNames && (controlNames.length !== m.controlNames.length || controlNames.some((n, i) => n !== m.controlNames![i]))) {
    throw new RigRegressorError(`${m.character}'s regressor was trained for other controls (${m.controlNames.join(', ')}) than the rig has; ${again}`);
  }
  const expression = m.inputs?.expression;
  if (!Array.isArray(expression) || expression.join() !== CANONICAL_LABELS.join()) throw new RigRegressorError(`the regressor's expression inputs are not the seven canonical expressions; ${again}`);
  if (m.inputDim !== GEOMETRY_DIM + expression.length) throw new RigRegressorError(`the regressor takes ${m.inputDim} inputs, not ${GEOMETRY_DIM} + ${expression.length}; ${again}`);
  const layers = m.layers;
  if (!Array.isArray(layers) || !layers.length) throw new RigRegressorError(`the regressor has no layers; ${again}`);
  let width = m.inputDim;
  layers.forEach((l, i) => {
    const last = i === layers.length - 1;
    if (!l || l.in !== width || !Number.isInteger(l.out) || l.out < 1) throw new RigRegressorError(`layer ${i} does not follow the one before it; ${again}`);
    if (l.activation !== (last ? 'sigmoid' : 'relu')) throw new RigRegressorError(`layer ${i}'s activation ${JSON.stringify(l.activation)} is not ${last ? 'sigmoid' : 'relu'}; ${again}`);
    width = l.out;
  });
  if (width !== m.controlNames.length) throw new RigRegressorError(`the regressor outputs ${width} values for ${m.controlNames.length} controls; ${again}`);
  if (typeof m.pack?.binarySha256 !== 'string' || typeof m.binary?.bytes !== 'number') throw new RigRegressorError(`the regressor does not say which pack and binary it belongs to; ${again}`);
  return m as RigRegressorMeta;
}

/** Unpack the weights; `packSha256` (the pack in use) must be the one the regressor was trained against. */
export function parseRegressor(meta: RigRegressorMeta, buffer: ArrayBuffer, packSha256?: string): RigRegressor {
  if (packSha256 !== undefined && packSha256 !== meta.pack.binarySha256) {
    throw new RigRegressorError(`${meta.character}'s regressor was trained against another expression database than the one loaded; ${again}`);
  }
  const floats = meta.layers.reduce((n, l) => n + l.in * l.out + l.out, 0);
  if (buffer.byteLength !== meta.binary.bytes || buffer.byteLength !== floats * 4) {
    throw new RigRegressorError(`${meta.binary.file} has ${buffer.byteLength} bytes; the layers need ${floats * 4}; ${again}`);
  }
  const all = new Float32Array(buffer);
  let offset = 0;
  const layers = meta.layers.map((l, i) => {
    const weights = all.subarray(offset, offset + l.in * l.out);
    offset += l.in * l.out;
    const bias = all.subarray(offset, offset + l.out);
    offset += l.out;
    return { inputs: l.in, outputs: l.out, weights, bias, relu: i < meta.layers.length - 1 };
  });
  if (!all.every(Number.isFinite)) throw new RigRegressorError(`${meta.binary.file} holds a value that is not a number; ${again}`);
  return { meta, layers };
}

/**
 * The 17 inputs: `query` is the retrieval's query geometry (relative, already divided by the pack's
 * geometryScale; mirrored with the performer as retrieval's is), `expression` the decided
 * expression over CANONICAL_LABELS (null: uniform, as trained for frames without one).
 */
export function regressorInputs(query: ArrayLike<number>, expression: ArrayLike<number> | null, out = new Float32Array(GEOMETRY_DIM + CANONICAL_LABELS.length)): Float32Array {
  if (query.length !== GEOMETRY_DIM) throw new RangeError(`the query has ${query.length} measurements, not ${GEOMETRY_DIM}`);
  const e = CANONICAL_LABELS.length;
  for (let k = 0; k < GEOMETRY_DIM; k++) out[k] = query[k];
  for (let k = 0; k < e; k++) out[GEOMETRY_DIM + k] = expression && expression.length === e ? expression[k] : 1 / e;
  return out;
}

/** The network's controls for one input vector, each in (0, 1). */
export function regress(regressor: RigRegressor, input: Float32Array): Float32Array {
  let h = input;
  for (const l of regressor.layers) {
    const next = new Float32Array(l.outputs);
    for (let o = 0; o < l.outputs; o++) {
      let s = l.bias[o];
      const row = o * l.inputs;
      for (let i = 0; i < l.inputs; i++) s += l.weights[row + i] * h[i];
      next[o] = l.relu ? Math.max(0, s) : 1 / (1 + Math.exp(-s));
    }
    h = next;
  }
  return h;
}
