import { describe, expect, it } from 'vitest';
import { geometricEq5 } from '../../../features/geometry';
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../../../geometry/blendshapes';
import { CANONICAL_EXPRESSIONS, type CanonicalExpression } from '../../types';
import { swapSide } from '../../mesh/blendshapeMorphs';
import { MAX_CONTROLS, MIN_CONTROLS, applyRigMapping, compileRigMapping, isBlendshapeName, keyPoseInto } from '../../mesh/stylised/rig';
import { FOX_ART, FOX_FACE } from '../art/fox';
import { computeTransforms, createMotionState, createTransformBuffer, Xf } from '../motion';
import { createRigPartBuffer, RIG_PARTS, RigPart, rigPartSide } from './controlRig';
import { FOX_CONTROL_RIG, foxDeformInto } from './foxDeform';
import { FOX_LANDMARK_COUNT, foxLandmarkPositionsInto, landmarks2dIntoMeshArray } from './foxLandmarks';
import { FOX_RIG } from './foxRig';
import { LandmarkReader } from '../../../testing/landmarkReader';
import { STYLISED_LANDMARK_GROUPS, STYLISED_LANDMARK_INDICES, type StylisedLandmarkGroup } from '../../mesh/stylised/landmarks';

const rig = FOX_RIG;
const N = rig.controlNames.length;
const L = FOX_ART.layout;

const zeros = (): Record<BlendshapeName, number> => Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, 0])) as Record<BlendshapeName, number>;
function controlsFor(scores: Partial<Record<BlendshapeName, number>>, mirror = true): Record<string, number> {
  const out = applyRigMapping(compileRigMapping(rig, mirror), { ...zeros(), ...scores }, new Float32Array(N));
  return Object.fromEntries(rig.controlNames.map((n, i) => [n, out[i]]));
}
const risen = (scores: Partial<Record<BlendshapeName, number>>, mirror = true) =>
  Object.entries(controlsFor(scores, mirror)).filter(([, v]) => v > 0.05).map(([n]) => n);

/** Controls with only `name` at `value`. */
function only(name: string, value = 1): Float32Array {
  const c = new Float32Array(N);
  c[rig.controlIndex[name as keyof typeof rig.controlIndex]] = value;
  return c;
}
const pose = (e: CanonicalExpression) => keyPoseInto(rig, e, new Float32Array(N));
const parts = (controls: ArrayLike<number>) => foxDeformInto(controls, createRigPartBuffer());

/** Landmark positions (viewBox px, y down) of the fox at some control values. */
class Face extends LandmarkReader {
  constructor(controls: ArrayLike<number>) {
    super(foxLandmarkPositionsInto(controls, new Float32Array(2 * FOX_LANDMARK_COUNT)), 2, true);
  }
  eq5(): Float64Array {
    return geometricEq5(landmarks2dIntoMeshArray(this.p, new Float64Array(478 * 3)));
  }
}

describe('FOX_RIG', () => {
  it('has 12-30 unique artist-named controls over [0, 1], none a blendshape name, each documented', () => {
    expect(N).toBeGreaterThanOrEqual(MIN_CONTROLS);
    expect(N).toBeLessThanOrEqual(MAX_CONTROLS);
    expect(new Set(rig.controlNames).size).toBe(N);
    for (const c of rig.controls) {
      expect(isBlendshapeName(c.name), c.name).toBe(false);
      expect(c.range).toEqual([0, 1]);
      expect(c.doc.length, c.name).toBeGreaterThan(10);
    }
    expect(rig.id).toBe(FOX_ART.id);
    expect(FOX_CONTROL_RIG.rig).toBe(rig);
    expect(rig.roles).toEqual({ jaw: 'jawDrop', blinkL: 'blinkL', blinkR: 'blinkR' });
  });

  it('opens the jaw with jawOpen, monotonically', () => {
    let last = -1;
    for (let t = 0; t <= 1.0001; t += 0.1) {
      const v = controlsFor({ jawOpen: t }).jawDrop;
      expect(v).toBeGreaterThanOrEqual(last);
      last = v;
    }
    expect(last).toBeGreaterThan(0.9);
    expect(controlsFor({}).jawDrop).toBe(0);
  });

  it("mirrors sides: the performer's left drives the character's own right (screen-left)", () => {
    for (const bs of ['mouthSmileLeft', 'eyeBlinkLeft', 'browDownLeft', 'eyeSquintLeft', 'mouthFrownLeft'] as const) {
      const mirrored = risen({ [bs]: 0.8 });
      expect(mirrored.some((n) => n.endsWith('R')), `${bs}: ${mirrored}`).toBe(true);
      expect(mirrored.filter((n) => n.endsWith('L')), bs).toEqual([]);
      const puppet = risen({ [bs]: 0.8 }, false);
      expect(puppet.filter((n) => n.endsWith('R')), bs).toEqual([]);
      expect(puppet.some((n) => n.endsWith('L'))).toBe(true);
    }
    expect(risen({ eyeBlinkLeft: 1 })).toContain('blinkR');
    expect(risen({ eyeBlinkRight: 1 })).toContain('blinkL');
  });

  it('is monotone in every positively weighted channel, and mirroring is exactly a side swap', () => {
    for (const name of rig.controlNames) {
      for (const [bs, w] of rig.mapping[name].terms) {
        if (w <= 0) continue;
        let last = -1;
        for (let t = 0; t <= 1.0001; t += 0.25) {
          const v = controlsFor({ [bs]: t }, false)[name];
          expect(v, `${name} ← ${bs}`).toBeGreaterThanOrEqual(last);
          last = v;
        }
        expect(last, `${name} ← ${bs}`).toBeGreaterThan(0);
        expect(controlsFor({ [swapSide(bs)]: 0.7 }, true)[name]).toBeCloseTo(controlsFor({ [bs]: 0.7 }, false)[name], 6);
      }
    }
  });

  it('maps extreme, negative and non-finite scores into [0, 1]', () => {
    const m = compileRigMapping(rig);
    const out = new Float32Array(N);
    for (const v of [1, 1e6, -1e6, Number.NaN, Number.POSITIVE_INFINITY]) {
      applyRigMapping(m, Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, v])), out);
      for (const c of out) expect(c >= 0 && c <= 1, `${v}`).toBe(true);
    }
  });

  it('has a key pose per canonical expression: neutral all zero, the others distinct, several controls each', () => {
    const seen = new Set<string>();
    for (const e of CANONICAL_EXPRESSIONS) {
      const on = Array.from(pose(e)).filter((v) => v > 0);
      if (e === 'neutral') expect(on, e).toEqual([]);
      else expect(on.length, e).toBeGreaterThanOrEqual(3);
      seen.add(Array.from(pose(e)).join());
    }
    expect(seen.size).toBe(CANONICAL_EXPRESSIONS.length);
  });
});

describe('foxDeformInto', () => {
  const rest = parts(new Float32Array(N));
  const at = (m: Float64Array, part: number) => Array.from(m.subarray(part, part + 6));
  /** Largest change of any entry of a part's matrix (translations in px, the rest ×100 so 0.01 counts as 1 px). */
  const change = (m: Float64Array, part: number) => Math.max(...at(m, part).map((v, i) => Math.abs(v - rest[part + i]) * (i < 4 ? 100 : 1)));

  it('at rest places the layers exactly where the swap-driven renderer does, and reproduces the closed mouth', () => {
    const xf = computeTransforms(createMotionState(), L, createTransformBuffer());
    const same = (a: number[], b: number[]) => a.forEach((v, i) => expect(v).toBeCloseTo(b[i], 9));
    same(at(rest, RigPart.EyeScreenLeft), Array.from(xf.subarray(Xf.EyeLeft, Xf.EyeLeft + 6)));
    same(at(rest, RigPart.EyeScreenRight), Array.from(xf.subarray(Xf.EyeRight, Xf.EyeRight + 6)));
    same(at(rest, RigPart.BrowScreenLeft), Array.from(xf.subarray(Xf.BrowLeft, Xf.BrowLeft + 6)));
    same(at(rest, RigPart.BrowScreenRight), Array.from(xf.subarray(Xf.BrowRight, Xf.BrowRight + 6)));
    same(at(rest, RigPart.Mouth), Array.from(xf.subarray(Xf.Mouth, Xf.Mouth + 6)));
    // Lids fully up, as the renderer draws an open eye; ears and nose untouched.
    same(at(rest, RigPart.LidScreenLeft), [1, 0, 0, 0, 0, -FOX_FACE.eyeRy - 1]);
    for (const p of ['Nose', 'EarScreenLeft', 'EarScreenRight', 'PupilScreenRight'] as const) same(at(rest, RigPart[p]), [1, 0, 0, 1, 0, 0]);
    // The upper lip halves carry the closed mouth's corner at (±20, -2): the 'closed' artwork's curl.
    same(at(rest, RigPart.UpperLipScreenRight), [1, -0.1, 0, 1, 0, 0]);
    same(at(rest, RigPart.UpperLipScreenLeft), [-1, -0.1, 0, 1, 0, 0]);
  });

  it('makes every control visible: at 1 each moves some part by more than a pixel', () => {
    for (const name of rig.controlNames) {
      const m = parts(only(name));
      const moved = RIG_PARTS.filter((p) => change(m, RigPart[p]) > 1);
      expect(moved.length, name).toBeGreaterThan(0);
    }
  });

  it('moves only their own side for one-sided …L / …R controls (own left is screen-right)', () => {
    const oneSided = rig.controlNames.filter((n) => /[LR]$/.test(n));
    expect(oneSided.length).toBeGreaterThanOrEqual(10);
    for (const name of oneSided) {
      const m = parts(only(name));
      const mine = name.endsWith('L') ? 'right' : 'left';
      const moved = RIG_PARTS.filter((p) => change(m, RigPart[p]) > 1e-9);
      expect(moved.length, name).toBeGreaterThan(0);
      for (const p of moved) expect(rigPartSide(p), `${name} moves ${p}`).toBe(mine);
    }
  });

  it('clamps its controls: NaN, infinities and out-of-range values give finite matrices, as if clamped', () => {
    const wild = Float32Array.from({ length: N }, (_, i) => [Number.NaN, Number.POSITIVE_INFINITY, Number.NEGATIVE_INFINITY, 7, -3][i % 5]);
    const clamped = Float32Array.from(wild, (v) => (v > 0 ? Math.min(1, v) : 0));
    const m = parts(wild);
    expect(Array.from(m).every(Number.isFinite)).toBe(true);
    expect(Array.from(m)).toEqual(Array.from(parts(clamped)));
    // Short input reads as zeros.
    expect(Array.from(parts([]))).toEqual(Array.from(rest));
    const lm = new Face(wild).p;
    expect(Array.from(lm).every(Number.isFinite)).toBe(true);
  });
});

describe('foxLandmarkPositionsInto', () => {
  const rest = new Face(new Float32Array(N));
  const group = (g: StylisedLandmarkGroup): readonly number[] => STYLISED_LANDMARK_GROUPS[g];

  it('puts the contours on the drawn parts at rest', () => {
    const { eyeRx: rx, eyeRy: ry } = FOX_FACE;
    // Own left eye is the screen-right one; every contour point lies on its white's outline.
    for (const [g, cx] of [['leftEyeContour', L.eyeRightX], ['rightEyeContour', L.eyeLeftX]] as const) {
      for (const mp of group(g)) expect(((rest.x(mp) - cx) / rx) ** 2 + ((rest.y(mp) - L.eyeY) / ry) ** 2, `${g} ${mp}`).toBeCloseTo(1, 6);
      // Outer corner (first point) away from the nose, inner corner (ninth) towards it.
      expect(Math.abs(rest.x(group(g)[0]) - L.headPivotX)).toBeGreaterThan(Math.abs(rest.x(group(g)[8]) - L.headPivotX));
    }
    // Brow tops on the upper edge of the brow strokes, inner point nearest the nose.
    for (const [g, cx] of [['leftBrowTop', L.browRightX], ['rightBrowTop', L.browLeftX]] as const) {
      for (const mp of group(g)) {
        expect(Math.abs(rest.x(mp) - cx)).toBeLessThan(15);
        expect(rest.y(mp) - L.browY).toBeGreaterThan(-8);
        expect(rest.y(mp) - L.browY).toBeLessThan(0);
      }
      expect(Math.abs(rest.x(group(g)[2]) - L.headPivotX)).toBeLessThan(Math.abs(rest.x(group(g)[0]) - L.headPivotX));
    }
    // Nose points on the nose pad, mouth corners at the closed mouth's ends.
    const n = FOX_FACE.nose;
    expect([rest.x(2), rest.y(2)]).toEqual([n.bottomX, n.bottomY]);
    expect([rest.x(358), rest.x(129), rest.y(358)]).toEqual([n.wingScreenRightX, n.wingScreenLeftX, n.wingY]);
    expect([rest.x(291), rest.y(291)]).toEqual([L.mouthX + 20, L.mouthY - 2]);
    expect([rest.x(61), rest.y(61)]).toEqual([L.mouthX - 20, L.mouthY - 2]);
  });

  it('lays the landmarks out like a face (y down, own left = +x)', () => {
    expect(rest.browY()).toBeLessThan(rest.meanY('leftUpperLid'));
    expect(rest.meanY('leftUpperLid')).toBeLessThan(rest.meanY('leftLowerLid'));
    expect(rest.meanY('leftLowerLid')).toBeLessThan(rest.y(rest.one('noseBottom')));
    expect(rest.y(rest.one('noseTop'))).toBeLessThan(rest.y(rest.one('noseBottom')));
    expect(rest.y(rest.one('noseBottom'))).toBeLessThan(rest.y(rest.one('upperLipTop')));
    expect(rest.y(rest.one('upperLipTop'))).toBeLessThan(rest.y(rest.one('lowerLipBottom')));
    expect(rest.y(rest.one('upperLipInner'))).toBe(rest.y(rest.one('lowerLipInner')));
    expect(rest.x(rest.one('mouthCornerLeft'))).toBeGreaterThan(L.headPivotX);
    expect(rest.x(rest.one('noseWingLeft'))).toBeGreaterThan(rest.x(rest.one('noseWingRight')));
    expect(rest.lidGap('left')).toBeGreaterThan(20);
    expect(rest.lidGap('right')).toBeCloseTo(rest.lidGap('left'), 6);
  });

  it('moves only own-side landmarks for one-sided controls', () => {
    for (const name of rig.controlNames.filter((n) => /[LR]$/.test(n))) {
      const f = new Face(only(name));
      let moved = 0;
      STYLISED_LANDMARK_INDICES.forEach((mp) => {
        const d = Math.hypot(f.x(mp) - rest.x(mp), f.y(mp) - rest.y(mp));
        if (d < 1e-6) return;
        moved++;
        // Own left (L) is +x of the centre line.
        expect(Math.sign(rest.x(mp) - L.headPivotX), `${name} moves ${mp}`).toBe(name.endsWith('L') ? 1 : -1);
      });
      expect(moved, name).toBeGreaterThan(0);
    }
  });

  it('follows the jaw, the blinks and the wide eyes', () => {
    const jaw = new Face(only('jawDrop'));
    expect(jaw.y(rest.one('lowerLipBottom')) - rest.y(rest.one('lowerLipBottom'))).toBeGreaterThan(20);
    expect(jaw.y(rest.one('lowerLipInner')) - jaw.y(rest.one('upperLipInner'))).toBeGreaterThan(20);
    expect(jaw.y(rest.one('upperLipTop'))).toBe(rest.y(rest.one('upperLipTop')));
    const blink = new Face(only('blinkL'));
    expect(blink.lidGap('left')).toBeLessThan(0.15 * rest.lidGap('left'));
    expect(blink.lidGap('right')).toBeCloseTo(rest.lidGap('right'), 6);
    expect(new Face(only('lidsWide')).lidGap('left')).toBeGreaterThan(rest.lidGap('left') + 4);
    expect(new Face(only('squintR')).lidGap('right')).toBeLessThan(rest.lidGap('right') - 8);
  });

  it('key poses move the landmarks as the expressions should', () => {
    const f = (e: CanonicalExpression) => new Face(pose(e));
    const surprise = f('surprise');
    expect(surprise.browY()).toBeLessThan(rest.browY() - 8);
    expect(surprise.y(rest.one('lowerLipBottom'))).toBeGreaterThan(rest.y(rest.one('lowerLipBottom')) + 10);
    expect(surprise.lidGap('left')).toBeGreaterThan(rest.lidGap('left'));
    expect(surprise.lidGap('right')).toBeGreaterThan(rest.lidGap('right'));

    const joy = f('joy');
    expect(joy.mouthWidth()).toBeGreaterThan(rest.mouthWidth() + 8);
    expect(joy.cornerY()).toBeLessThan(rest.cornerY() - 5);

    const anger = f('anger');
    expect(anger.innerBrowY()).toBeGreaterThan(rest.innerBrowY() + 5);

    const sadness = f('sadness');
    expect(sadness.innerBrowY()).toBeLessThan(rest.innerBrowY() - 4);
    expect(sadness.cornerY()).toBeGreaterThan(rest.cornerY() + 5);

    const disgust = f('disgust');
    expect(disgust.y(rest.one('upperLipTop'))).toBeLessThan(rest.y(rest.one('upperLipTop')) - 3);
    expect(disgust.y(rest.one('noseBottom'))).toBeLessThan(rest.y(rest.one('noseBottom')) - 2);

    const fear = f('fear');
    expect(fear.browY()).toBeLessThan(rest.browY() - 4);
    expect(fear.lidGap('left')).toBeGreaterThan(rest.lidGap('left'));
    expect(fear.mouthWidth()).toBeGreaterThan(rest.mouthWidth() + 8);

    expect(Array.from(f('neutral').p)).toEqual(Array.from(rest.p));
  });

  it('gives geometricEq5 features that read each expression like a face', () => {
    // EQ5_NAMES order: brow heights L/R, lid heights L/R, nose height, upper/lower lip, corner widths L/R, nose width.
    const e = (x: CanonicalExpression) => new Face(pose(x)).eq5();
    const n = rest.eq5();
    expect(Array.from(n).every(Number.isFinite)).toBe(true);
    const s = e('surprise');
    for (const i of [0, 1, 2, 3]) expect(s[i], `surprise eq5[${i}]`).toBeGreaterThan(n[i]);
    expect(s[6]).toBeGreaterThan(n[6] + 5);
    const j = e('joy');
    for (const i of [7, 8]) expect(j[i], `joy eq5[${i}]`).toBeGreaterThan(n[i] + 4);
    const a = e('anger');
    for (const i of [0, 1]) expect(a[i], `anger eq5[${i}]`).toBeLessThan(n[i]);
    const fear = e('fear');
    for (const i of [2, 3]) expect(fear[i], `fear eq5[${i}]`).toBeGreaterThan(n[i]);
    const d = e('disgust');
    expect(d[9], 'snarl widens the nose').toBeGreaterThan(n[9]);
    // Every expression is its own point in eq5 space.
    const keys = CANONICAL_EXPRESSIONS.map((x) => Array.from(e(x), (v) => v.toFixed(2)).join());
    expect(new Set(keys).size).toBe(CANONICAL_EXPRESSIONS.length);
  });
});
