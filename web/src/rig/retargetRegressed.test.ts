/** Regressed mode (seed 002): the rig regressor sets the controls, the decided expression keys the transitions. */
import { describe, expect, it } from 'vitest';
import { CANONICAL_LABELS } from '../classify/canonicalLabels';
import { EQ5_NAMES } from '../features/geometry';
import { buildPack, type PackEntry } from '../testing/retargetPack';
import { AUTO_NEUTRAL_FRAMES, INITIAL_RETARGET_STATE, createRetriever, retargetStep, type RetargetInput, type RetargetState } from './retarget';
import { RIG_REGRESSOR_FORMAT, RIG_REGRESSOR_VERSION, checkRegressorMeta, parseRegressor, type RigRegressor } from './regressor';
import { parseRetargetPack } from './retargetPack';

const G = EQ5_NAMES.length;
const E = CANONICAL_LABELS.length;
const SURPRISE = CANONICAL_LABELS.indexOf('surprise');
const one = (k: number) => Array.from({ length: E }, (_, j) => (j === k ? 1 : 0));
const rest = Array.from({ length: G }, () => 0);
const entries: PackEntry[] = [
  { expression: one(CANONICAL_LABELS.indexOf('neutral')), geometry: rest, controls: [0, 0], label: 'neutral' },
  { expression: one(CANONICAL_LABELS.indexOf('joy')), geometry: rest, controls: [0, 1], label: 'joy' },
];
// Geometry in units of a spread of 1: the regressor sees the relative eq. 5 as is.
const { meta: packMeta, binary } = buildPack('pip', entries, { alpha: 0.5, beta: 0.5, expressionFeature: 'decision', geometryScale: new Array(G).fill(1) });
const retriever = createRetriever(parseRetargetPack(packMeta, binary));

/** One sigmoid layer: control 0 follows the surprise probability, control 1 the left brow (eq. 5 0), σ(12·x − 6). */
function regressor(): RigRegressor {
  const inputs = G + E;
  const w = new Float32Array(2 * inputs);
  w[G + SURPRISE] = 12;
  w[inputs + 0] = 12;
  const blob = new Float32Array([...w, -6, -6]);
  const meta = checkRegressorMeta({
    format: RIG_REGRESSOR_FORMAT, version: RIG_REGRESSOR_VERSION, character: 'pip', variant: 'light', controlNames: ['c0', 'c1'],
    inputs: { expression: CANONICAL_LABELS }, inputDim: inputs,
    layers: [{ in: inputs, out: 2, activation: 'sigmoid' }], pack: { file: 'pip.pack.json', binarySha256: 'x' }, binary: { file: 'pip.regressor.bin', sha256: '', bytes: blob.byteLength },
  });
  return parseRegressor(meta, blob.buffer);
}

const sigma = (x: number) => 1 / (1 + Math.exp(-x));
/** eq. 5 with the left brow (measurement 0) raised by `brow` relative to a neutral of 10. */
const frame = (i: number, expression: number[] | null, brow = 0): RetargetInput => ({
  timestampMs: i * 33, landmarks: new Float32Array(3), widthPx: 640, heightPx: 480, eq5: Array.from({ length: G }, (_, k) => (k === 0 ? 10 * (1 + brow) : 10)), expression,
});
const settings = { characterId: 'pip', mode: 'regressed' as const, mirror: false };

function warm(): RetargetState {
  let s = INITIAL_RETARGET_STATE;
  for (let i = 0; i < AUTO_NEUTRAL_FRAMES; i++) [s] = retargetStep(s, frame(i, one(0)), retriever, settings, regressor());
  return { ...s, controls: null };
}

describe('retargetStep in regressed mode', () => {
  it('shows the network’s controls, not the retrieved entry’s, labelled with the decided expression', () => {
    const [, pose] = retargetStep(warm(), frame(20, one(SURPRISE)), retriever, settings, regressor());
    expect(pose?.mode).toBe('regressed');
    expect(pose?.label).toBe('surprise');
    expect(pose!.controls[0]).toBeCloseTo(sigma(6), 3); // surprise opens control 0, which no entry does
    expect(pose!.controls[1]).toBeCloseTo(sigma(-6), 3); // brows at rest
  });

  it('without its regressor it shows the retrieved pose and says perceptual', () => {
    const [, pose] = retargetStep(warm(), frame(20, one(CANONICAL_LABELS.indexOf('joy'))), retriever, settings, null);
    expect(pose).toMatchObject({ mode: 'perceptual', label: 'joy', controls: [0, 1] });
  });

  it('mirrored, the performer’s own-left brow is read as the character’s own right', () => {
    const [, plain] = retargetStep(warm(), frame(20, one(0), 1), retriever, settings, regressor());
    const [, mirrored] = retargetStep(warm(), frame(20, one(0), 1), retriever, { ...settings, mirror: true }, regressor());
    expect(plain!.controls[1]).toBeCloseTo(sigma(6), 3);
    expect(mirrored!.controls[1]).toBeCloseTo(sigma(-6), 3);
  });

  it('a change of the decided expression is a key frame: the controls go there over five frames', () => {
    let s = warm();
    let pose;
    for (let i = 0; i < 10; i++) [s, pose] = retargetStep(s, frame(20 + i, one(0)), retriever, settings, regressor());
    const before = pose!.controls[0];
    const seen: number[] = [];
    for (let i = 0; i < 7; i++) {
      [s, pose] = retargetStep(s, frame(30 + i, one(SURPRISE)), retriever, settings, regressor());
      seen.push(pose!.controls[0]);
    }
    // Frame k of the transition shows k/5 of the way: no pop on the first frame.
    expect(seen[0] - before).toBeCloseTo((sigma(6) - before) / 5, 2);
    expect(seen[4]).toBeCloseTo(sigma(6), 3);
    expect(pose?.label).toBe('surprise');
  });
});
