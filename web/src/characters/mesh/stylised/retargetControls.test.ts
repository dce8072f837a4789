import { describe, expect, it } from 'vitest';
import type { RetargetPose } from '../../../rig/retarget';
import { composeRetargetControls, measuredControls } from './retargetControls';
import { STYLISED_RIGS } from './rigs';

const roles = { jaw: 0, blinkL: 1, blinkR: 2, measured: [0, 1] };
const pose = (mode: RetargetPose['mode']): RetargetPose => ({ characterId: 'pip', mode, entry: 7, label: 'surprise', labelSource: 'construction', controls: [0.9, 0.3, 0.3, 0.7], expressionUsed: true });
const live = Float32Array.of(0.1, 1, 0, 0.2);

describe('composeRetargetControls', () => {
  it('perceptual: the retrieved pose as is, gaze at rest', () => {
    const out = new Float32Array(4);
    expect(composeRetargetControls(out, live, pose('perceptual'), roles, false)).toBe(false);
    expect(Array.from(out)).toEqual([0.9, 0.3, 0.3, 0.7].map(Math.fround));
  });

  it('perceptual with eyes untrackable: the auto-blink still plays', () => {
    const out = new Float32Array(4);
    composeRetargetControls(out, live, pose('perceptual'), roles, true);
    expect(Array.from(out.subarray(0, 3))).toEqual([0.9, 1, 0].map(Math.fround));
  });

  it('blend: the pose, with the live jaw, the lids closing with a blink, and the gaze following', () => {
    const out = new Float32Array(4);
    expect(composeRetargetControls(out, live, pose('blend'), roles, false)).toBe(true);
    expect(Array.from(out)).toEqual([0.1, 1, 0.3, 0.7].map(Math.fround));
  });

  it('regressed: the network’s controls, with the larger of network and geometry where the geometry measures', () => {
    const out = new Float32Array(4);
    expect(composeRetargetControls(out, live, pose('regressed'), roles, false)).toBe(true);
    // jaw 0.9 > live 0.1 stays; blinkL takes the live 1; blinkR and the last control are not measured.
    expect(Array.from(out)).toEqual([0.9, 1, 0.3, 0.7].map(Math.fround));
  });
});

describe('measuredControls', () => {
  it.each(STYLISED_RIGS.map((r) => [r.id, r] as const))('%s: jaw and blinks are measured, a puffed cheek or a snarl is not', (_id, rig) => {
    const measured = new Set(measuredControls(rig).map((i) => rig.controlNames[i]));
    expect(measured.has(rig.roles.jaw) && measured.has(rig.roles.blinkL) && measured.has(rig.roles.blinkR)).toBe(true);
    expect(measured.size).toBeLessThan(rig.controlNames.length);
  });
});
