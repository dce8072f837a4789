import { describe, expect, it } from 'vitest';
import { BLENDSHAPE_NAMES } from '../../geometry/blendshapes';
import { rigWithBlendshapes } from '../../testing/rigFrames';
import {
  DEFAULT_MORPH_GAINS,
  applyMorphMapping,
  blinkFromEyeOpen,
  createMorphMapping,
  sourceBlendshapeFor,
  swapSide,
} from './blendshapeMorphs';

function dictOf(names: string[]): Record<string, number> {
  return Object.fromEntries(names.map((n, i) => [n, i]));
}

describe('swapSide / sourceBlendshapeFor', () => {
  it('swaps only a trailing side suffix', () => {
    expect(swapSide('eyeBlinkLeft')).toBe('eyeBlinkRight');
    expect(swapSide('mouthRight')).toBe('mouthLeft');
    expect(swapSide('jawOpen')).toBe('jawOpen');
    expect(swapSide('LeftyThing')).toBe('LeftyThing');
  });

  it('mirrors: the character morph X_Left is driven by the performer blendshape X_Right', () => {
    expect(sourceBlendshapeFor('eyeBlinkLeft')).toBe('eyeBlinkRight');
    expect(sourceBlendshapeFor('mouthSmileRight')).toBe('mouthSmileLeft');
    expect(sourceBlendshapeFor('mouthLeft')).toBe('mouthRight');
    expect(sourceBlendshapeFor('jawOpen')).toBe('jawOpen');
    expect(sourceBlendshapeFor('eyeBlinkLeft', false)).toBe('eyeBlinkLeft');
  });

  it('resolves every one of the 52 names to another of the 52, and nothing else', () => {
    for (const n of BLENDSHAPE_NAMES) expect(BLENDSHAPE_NAMES).toContain(sourceBlendshapeFor(n));
    expect(sourceBlendshapeFor('tongueOut')).toBeNull();
    expect(sourceBlendshapeFor('hatTilt')).toBeNull();
  });
});

describe('createMorphMapping + applyMorphMapping', () => {
  it('drives the mirrored side: the performer blinking their left eye closes the screen-left (character right) eye', () => {
    const dict = dictOf(['eyeBlinkLeft', 'eyeBlinkRight']);
    const mapping = createMorphMapping(dict, { gains: {} });
    const influences = [0, 0];
    applyMorphMapping(mapping, rigWithBlendshapes({ eyeBlinkLeft: 0.7 }).blendshapes, influences);
    expect(influences[dict.eyeBlinkRight]).toBeCloseTo(0.7);
    expect(influences[dict.eyeBlinkLeft]).toBe(0);
  });

  it('applies per-source gains, then clamps to [0, max]', () => {
    const dict = dictOf(['jawOpen', 'mouthPucker', 'browInnerUp']);
    const mapping = createMorphMapping(dict, { gains: { jawOpen: 2, browInnerUp: 1.5 }, maxInfluence: { mouthPucker: 0.5 } });
    const influences = [0, 0, 0];
    applyMorphMapping(mapping, { jawOpen: 0.3, mouthPucker: 0.9, browInnerUp: 0.9 }, influences);
    expect(influences[0]).toBeCloseTo(0.6);
    expect(influences[1]).toBeCloseTo(0.5);
    expect(influences[2]).toBe(1);
  });

  it('uses the default gains when none are given', () => {
    const mapping = createMorphMapping(dictOf(['jawOpen']));
    const influences = [0];
    applyMorphMapping(mapping, { jawOpen: 0.5 }, influences);
    expect(influences[0]).toBeCloseTo(0.5 * DEFAULT_MORPH_GAINS.jawOpen!);
  });

  it('treats negative, missing and non-finite scores as 0 instead of keeping a stale influence', () => {
    const mapping = createMorphMapping(dictOf(['jawOpen', 'cheekPuff', 'mouthFunnel']), { gains: {} });
    const influences = [0.4, 0.4, 0.4];
    applyMorphMapping(mapping, { jawOpen: -0.5, cheekPuff: Number.NaN }, influences);
    expect(influences).toEqual([0, 0, 0]);
  });

  it('leaves targets that are not blendshapes untouched', () => {
    const dict = dictOf(['wiggleEars', 'jawOpen', 'tongueOut']);
    const mapping = createMorphMapping(dict, { gains: {} });
    expect(mapping.targetIndex).toEqual([dict.jawOpen]);
    const influences = [0.25, 0, 0.75];
    applyMorphMapping(mapping, { jawOpen: 1 }, influences);
    expect(influences).toEqual([0.25, 1, 0.75]);
  });

  it('honours the dictionary indices rather than insertion order', () => {
    const mapping = createMorphMapping({ mouthSmileLeft: 3, jawOpen: 0 }, { gains: {} });
    const influences = [0, 0, 0, 0];
    applyMorphMapping(mapping, { mouthSmileRight: 0.8, jawOpen: 0.1 }, influences);
    expect(influences).toEqual([0.1, 0, 0, 0.8]);
  });
});

describe('blinkFromEyeOpen', () => {
  it('maps openness to blink and clamps wide or broken values', () => {
    expect(blinkFromEyeOpen(1)).toBe(0);
    expect(blinkFromEyeOpen(0)).toBe(1);
    expect(blinkFromEyeOpen(0.25)).toBeCloseTo(0.75);
    expect(blinkFromEyeOpen(1.4)).toBe(0);
    expect(blinkFromEyeOpen(-1)).toBe(1);
    expect(blinkFromEyeOpen(Number.NaN)).toBe(0);
  });
});
