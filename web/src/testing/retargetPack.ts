/**
 * Small retarget packs built in memory (docs/formats/retarget-pack.md layout), for tests of the
 * pack reader, the retrieval and the pipeline's retarget step.
 */
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { EQ5_NAMES } from '../features/geometry';
import { seededUniform } from '../geometry/seededRandom';
import { LABEL_SOURCES, RETARGET_PACK_FORMAT, RETARGET_PACK_VERSION, type ExpressionFeature } from '../rig/retargetPack';

export interface PackEntry {
  /** featureDim non-negative values (normalised to a distribution here). */
  readonly expression: readonly number[];
  /** eq. 5 relative to the character's neutral (10 values). */
  readonly geometry: readonly number[];
  /** Control values in [0, 1]. */
  readonly controls: readonly number[];
  readonly label: (typeof CANONICAL_LABELS)[number];
  readonly labelSource?: (typeof LABEL_SOURCES)[number];
}

export interface BuiltPack {
  readonly meta: Record<string, unknown>;
  readonly binary: ArrayBuffer;
}

const align4 = (n: number) => Math.ceil(n / 4) * 4;

/** A pack of these entries for `character` (its controls named c0, c1, …). */
export function buildPack(
  character: string,
  entries: readonly PackEntry[],
  options: { alpha?: number; beta?: number; geometryScale?: number[]; expressionFeature?: ExpressionFeature } = {},
): BuiltPack {
  const n = entries.length;
  const d = entries[0].expression.length;
  const g = EQ5_NAMES.length;
  const c = entries[0].controls.length;
  const arrays = [
    { name: 'index', dtype: 'uint16', shape: [n], bytes: 2 * n },
    { name: 'expression', dtype: 'float32', shape: [n, d], bytes: 4 * n * d },
    { name: 'geometry', dtype: 'float32', shape: [n, g], bytes: 4 * n * g },
    { name: 'controls', dtype: 'uint8', shape: [n, c], bytes: n * c },
    { name: 'label', dtype: 'uint8', shape: [n], bytes: n },
    { name: 'labelSource', dtype: 'uint8', shape: [n], bytes: n },
  ];
  const total = arrays.reduce((s, a) => s + align4(a.bytes), 0);
  const buf = new ArrayBuffer(total);
  let off = 0;
  const next = (bytes: number) => {
    const at = off;
    off += align4(bytes);
    return at;
  };
  const index = new Uint16Array(buf, next(arrays[0].bytes), n);
  const expression = new Float32Array(buf, next(arrays[1].bytes), n * d);
  const geometry = new Float32Array(buf, next(arrays[2].bytes), n * g);
  const controls = new Uint8Array(buf, next(arrays[3].bytes), n * c);
  const label = new Uint8Array(buf, next(arrays[4].bytes), n);
  const source = new Uint8Array(buf, next(arrays[5].bytes), n);
  entries.forEach((e, i) => {
    index[i] = i * 2; // database entries need not be consecutive (degenerate ones are left out)
    const sum = e.expression.reduce((s, v) => s + Math.max(0, v) + 1e-12, 0);
    e.expression.forEach((v, k) => (expression[i * d + k] = (Math.max(0, v) + 1e-12) / sum));
    e.geometry.forEach((v, k) => (geometry[i * g + k] = v));
    e.controls.forEach((v, k) => (controls[i * c + k] = Math.round(v * 255)));
    label[i] = CANONICAL_LABELS.indexOf(e.label);
    source[i] = LABEL_SOURCES.indexOf(e.labelSource ?? 'construction');
  });
  const meta = {
    format: RETARGET_PACK_FORMAT,
    version: RETARGET_PACK_VERSION,
    character,
    displayName: character,
    database: { seed: 1, count: 2 * n, planVersion: 1 },
    controlNames: Array.from({ length: c }, (_, k) => `c${k}`),
    eq5Names: [...EQ5_NAMES],
    neutralEq5: Array.from({ length: g }, () => 10),
    geometryScale: options.geometryScale ?? Array.from({ length: g }, () => 1),
    labels: [...CANONICAL_LABELS],
    labelSources: [...LABEL_SOURCES],
    // Seven values are a distribution over the canonical expressions (a 'decision' pack); other widths, FC6-like features.
    expressionFeature: options.expressionFeature ?? (d === CANONICAL_LABELS.length ? 'decision' : 'fc6'),
    alpha: options.alpha ?? 0.5,
    beta: options.beta ?? 0.5,
    featureDim: d,
    entries: n,
    binary: { file: `${character}.pack.bin`, bytes: total, arrays: arrays.map(({ name, dtype, shape }) => ({ name, dtype, shape })) },
  };
  return { meta, binary: buf };
}

/** `n` random entries (seeded): sparse expression features, geometry in ±0.5, controls in [0, 1]. */
export function randomEntries(n: number, seed: number, featureDim = 16, controlCount = 12): PackEntry[] {
  const u = seededUniform(seed);
  return Array.from({ length: n }, (_, i) => ({
    expression: Array.from({ length: featureDim }, () => (u() < 0.4 ? u() * 3 : 0)),
    geometry: Array.from({ length: EQ5_NAMES.length }, () => u() - 0.5),
    controls: Array.from({ length: controlCount }, () => (u() < 0.3 ? u() : 0)),
    label: CANONICAL_LABELS[i % CANONICAL_LABELS.length],
    labelSource: i % 3 === 0 ? 'construction' : 'network',
  }));
}
