/** The evaluation's retargeting runs the app's own steps: regressed composition and whole-recording sequences. */
import { describe, expect, it } from 'vitest';
import { CANONICAL_LABELS } from '../../../classify/canonicalLabels';
import { EQ5_NAMES } from '../../../features/geometry';
import { createRetriever } from '../../../rig/retarget';
import { RIG_REGRESSOR_FORMAT, RIG_REGRESSOR_VERSION, checkRegressorMeta, parseRegressor } from '../../../rig/regressor';
import { parseRetargetPack } from '../../../rig/retargetPack';
import { buildPack } from '../../../testing/retargetPack';
import { applyRigMapping, compileRigMapping } from './rig';
import { measuredControls } from './retargetControls';
import { regressedFrame, retargetSequence, type EvalCharacter, type EvalFrame } from './retargetEval';
import { PIP_RIG } from './rigs';

const C = PIP_RIG.controlNames.length;
const G = EQ5_NAMES.length;
const one = (label: string) => CANONICAL_LABELS.map((l) => (l === label ? 1 : 0));
const { meta, binary } = buildPack('pip', [
  { expression: one('neutral'), geometry: new Array(G).fill(0), controls: new Array(C).fill(0), label: 'neutral' },
  { expression: one('joy'), geometry: new Array(G).fill(0), controls: new Array(C).fill(1), label: 'joy' },
], { alpha: 0.5, beta: 0.5, expressionFeature: 'decision' });
const pack = parseRetargetPack(meta, binary); // its controls are named c0…: the pack is pip's by id, the rig's by count
// Zero weights and biases: every control reads σ(0) = ½ whatever the frame.
const inputs = G + CANONICAL_LABELS.length;
const regressor = parseRegressor(
  checkRegressorMeta({
    format: RIG_REGRESSOR_FORMAT, version: RIG_REGRESSOR_VERSION, character: 'pip', variant: 'light', controlNames: PIP_RIG.controlNames,
    inputs: { expression: CANONICAL_LABELS }, inputDim: inputs, layers: [{ in: inputs, out: C, activation: 'sigmoid' }],
    pack: { file: 'pip.pack.json', binarySha256: 'x' }, binary: { file: 'b', sha256: '', bytes: 4 * (inputs * C + C) },
  }),
  new ArrayBuffer(4 * (inputs * C + C)),
);
const pip: EvalCharacter = { rig: PIP_RIG, retriever: createRetriever(pack), regressor };
const neutral = new Array(G).fill(10);
const frame = (i: number, label: string, jaw: number): EvalFrame => ({ timestampMs: i * 33, eq5: neutral, expression: one(label), blendshapes: { jawOpen: jaw } });

describe('regressedFrame', () => {
  it('shows the network’s controls, and the geometric mapping’s where it measures more', () => {
    const controls = regressedFrame(pip, neutral, frame(0, 'joy', 1))!;
    const live = applyRigMapping(compileRigMapping(PIP_RIG), { jawOpen: 1 }, new Float32Array(C));
    const measured = new Set(measuredControls(PIP_RIG));
    controls.forEach((v, k) => expect(v).toBeCloseTo(measured.has(k) ? Math.max(0.5, live[k]) : 0.5, 5));
    expect(controls[PIP_RIG.controlIndex[PIP_RIG.roles.jaw]]).toBeGreaterThan(0.5); // the open jaw wins over ½
  });
  it('is null without a regressor', () => {
    expect(regressedFrame({ ...pip, regressor: null }, neutral, frame(0, 'joy', 1))).toBeNull();
  });
});

describe('retargetSequence', () => {
  const frames = [...Array.from({ length: 8 }, (_, i) => frame(i, 'neutral', 0)), ...Array.from({ length: 8 }, (_, i) => frame(8 + i, 'joy', 0))];
  it('keys every frame by the decided expression, in every mode', () => {
    for (const mode of ['geometric', 'perceptual', 'regressed'] as const) {
      const s = retargetSequence(pip, mode, neutral, frames);
      expect(s.controls).toHaveLength(16);
      expect(s.keys.slice(6, 10)).toEqual(['neutral', 'neutral', 'joy', 'joy']);
    }
  });
  it('perceptual eases the swap to the joy entry over five frames instead of popping', () => {
    const s = retargetSequence(pip, 'perceptual', neutral, frames);
    const grin = PIP_RIG.controlIndex.grinL;
    expect(s.controls[7][grin]).toBe(0);
    expect(s.controls[8][grin]).toBeCloseTo(0.2, 2);
    expect(s.controls[12][grin]).toBeCloseTo(1, 2);
  });
});
