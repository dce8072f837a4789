import { describe, expect, it } from 'vitest';
import { restRig } from '../../testing/rigFrames';
import { computeTransforms, createMotionState, createTransformBuffer, IDLE_EASE_TAU_MS, lidClosure, mouthOpenScale, updateMotion, Xf } from './motion';
import { FOX_ART } from './art/fox';

const L = FOX_ART.layout;

/** Map a point through the matrix at `at`. */
function apply(m: Float64Array, at: number, x: number, y: number): [number, number] {
  return [m[at] * x + m[at + 2] * y + m[at + 4], m[at + 1] * x + m[at + 3] * y + m[at + 5]];
}

describe('updateMotion', () => {
  it('copies the rig while a face is tracked', () => {
    const s = createMotionState();
    updateMotion(s, restRig({ jawOpen: 0.7, gazeX: -0.5, timestampMs: 10 }));
    expect(s).toMatchObject({ jawOpen: 0.7, gazeX: -0.5, faceFound: true });
  });

  it('holds then eases back to rest while the face is lost', () => {
    const s = createMotionState();
    updateMotion(s, restRig({ jawOpen: 0.8, headRollRad: 0.4, eyeOpenScreenLeft: 0, timestampMs: 0 }));
    updateMotion(s, restRig({ faceFound: false, jawOpen: 0, headRollRad: 0, timestampMs: 16 }));
    // One frame later it has barely moved: a dropout must not snap.
    expect(s.jawOpen).toBeGreaterThan(0.78);
    expect(s.faceFound).toBe(false);
    for (let t = 32; t <= 6 * IDLE_EASE_TAU_MS; t += 16) updateMotion(s, restRig({ faceFound: false, timestampMs: t }));
    expect(s.jawOpen).toBeLessThan(0.01);
    expect(s.headRollRad).toBeLessThan(0.01);
    expect(s.eyeOpenScreenLeft).toBeGreaterThan(0.99);
    expect(s.headScale).toBeCloseTo(1, 2);
  });

  it('ease rate follows elapsed time, not frame count', () => {
    const a = createMotionState();
    const b = createMotionState();
    updateMotion(a, restRig({ jawOpen: 1, timestampMs: 0 }));
    updateMotion(b, restRig({ jawOpen: 1, timestampMs: 0 }));
    for (let t = 10; t <= 400; t += 10) updateMotion(a, restRig({ faceFound: false, timestampMs: t }));
    for (let t = 40; t <= 400; t += 40) updateMotion(b, restRig({ faceFound: false, timestampMs: t }));
    expect(a.jawOpen).toBeCloseTo(b.jawOpen, 6);
    expect(a.jawOpen).toBeCloseTo(Math.exp(-400 / IDLE_EASE_TAU_MS), 6);
  });
});

describe('computeTransforms', () => {
  function xfFor(over: Parameters<typeof restRig>[0]): Float64Array {
    const s = createMotionState();
    updateMotion(s, restRig(over));
    return computeTransforms(s, L, createTransformBuffer());
  }

  it('rest leaves the head and body untransformed', () => {
    const m = xfFor({});
    expect(Array.from(m.subarray(Xf.Head, Xf.Head + 6)).map((v) => v + 0)).toEqual([1, 0, 0, 1, 0, 0]);
    expect(Array.from(m.subarray(Xf.Body, Xf.Body + 6)).map((v) => v + 0)).toEqual([1, 0, 0, 1, 0, 0]);
  });

  it('head offset +y moves the head up the screen, +x to the right', () => {
    const m = xfFor({ headOffsetX: 0.2, headOffsetY: 0.2 });
    const [x, y] = apply(m, Xf.Head, L.headPivotX, L.headPivotY);
    expect(x).toBeCloseTo(L.headPivotX + 0.2 * L.headTravelPxPerFaceWidth);
    expect(y).toBeCloseTo(L.headPivotY - 0.2 * L.headTravelPxPerFaceWidth);
  });

  it('positive roll turns the head counter-clockwise on screen about the neck', () => {
    const m = xfFor({ headRollRad: 0.3 });
    const [px, py] = apply(m, Xf.Head, L.headPivotX, L.headPivotY);
    expect(px).toBeCloseTo(L.headPivotX);
    expect(py).toBeCloseTo(L.headPivotY);
    // The top of the head swings to screen-left when turning counter-clockwise.
    const [tx] = apply(m, Xf.Head, L.headPivotX, L.headPivotY - 100);
    expect(tx).toBeLessThan(L.headPivotX - 20);
  });

  it('head scale grows the head about the neck', () => {
    const m = xfFor({ headScale: 1.2 });
    const [, y] = apply(m, Xf.Head, L.headPivotX, L.headPivotY - 100);
    expect(y).toBeCloseTo(L.headPivotY - 120);
  });

  it('brows rise with browRaise per side; the right brow and eye are mirrored', () => {
    const m = xfFor({ browRaiseScreenLeft: 1, browRaiseScreenRight: -0.5 });
    expect(m[Xf.BrowLeft + 5]).toBeCloseTo(L.browY - L.browTravelPx);
    expect(m[Xf.BrowRight + 5]).toBeCloseTo(L.browY + 0.5 * L.browTravelPx);
    expect(m[Xf.BrowRight]).toBe(-1);
    expect(m[Xf.EyeRight]).toBe(-1);
  });

  it('yaw to screen-right slides the features right and the back layer left', () => {
    const m = xfFor({ headYawRad: 0.5 });
    expect(m[Xf.Features + 4]).toBeGreaterThan(5);
    expect(m[Xf.Back + 4]).toBeLessThan(-1);
  });

  it('huge offsets are clamped so the character stays in frame', () => {
    const m = xfFor({ headOffsetX: 50 });
    expect(m[Xf.Head + 4]).toBeLessThan(L.viewBoxWidth / 2);
  });
});

describe('lid and mouth helpers', () => {
  it.each([[1, 0], [0, 1], [0.25, 0.75], [1.4, 0], [-0.2, 1]])('lidClosure(%f) = %f', (open, closure) => {
    expect(lidClosure(open)).toBeCloseTo(closure);
  });

  it('mouth interior scales from its minimum to full with jawOpen', () => {
    expect(mouthOpenScale(0.4, 0)).toBeCloseTo(0.4);
    expect(mouthOpenScale(0.4, 1)).toBeCloseTo(1);
    expect(mouthOpenScale(0.4, 0.5)).toBeCloseTo(0.7);
  });
});
