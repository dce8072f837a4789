/**
 * Continuous motion (no DOM): the channel values a cutout displays, and the affine transforms they
 * become. While the face is tracked the displayed values are the rig's (rig.ts already smooths);
 * while it is lost they ease from the last tracked pose back to rest, slowly, so a dropout reads as
 * the character relaxing rather than snapping.
 */
import type { RigFrame } from '../types';
import type { SwapChannels } from './swapLogic';
import type { CutoutLayout } from './art/types';

/** Time constant of the ease back to rest while no face is tracked. */
export const IDLE_EASE_TAU_MS = 1200;
/** Longest frame gap honoured by the idle ease, so a stalled tab does not jump straight to rest. */
const MAX_EASE_STEP_MS = 100;
/** Head offsets are clamped to this many rest-face widths, so the character stays in frame. */
const MAX_HEAD_OFFSET_FACE_WIDTHS = 0.9;

/** The displayed channel values (mutable; create with createMotionState()). */
export interface MotionState extends SwapChannels {
  faceFound: boolean;
  lastTimestampMs: number;
  headOffsetX: number;
  headOffsetY: number;
  headScale: number;
  headRollRad: number;
  headYawRad: number;
  headPitchRad: number;
  gazeX: number;
  gazeY: number;
  mouthStretch: number;
  mouthShiftX: number;
  jawOpen: number;
  mouthSmile: number;
  mouthFrown: number;
  mouthPucker: number;
  mouthFunnel: number;
  eyeOpenScreenLeft: number;
  eyeOpenScreenRight: number;
  browRaiseScreenLeft: number;
  browRaiseScreenRight: number;
  browInnerUp: number;
}

type EasedKey = Exclude<keyof MotionState, 'faceFound' | 'lastTimestampMs'>;

/** Rest value of every eased channel. */
const REST: Readonly<Record<EasedKey, number>> = {
  headOffsetX: 0, headOffsetY: 0, headScale: 1, headRollRad: 0, headYawRad: 0, headPitchRad: 0,
  gazeX: 0, gazeY: 0, mouthStretch: 0, mouthShiftX: 0, jawOpen: 0, mouthSmile: 0, mouthFrown: 0,
  mouthPucker: 0, mouthFunnel: 0, eyeOpenScreenLeft: 1, eyeOpenScreenRight: 1,
  browRaiseScreenLeft: 0, browRaiseScreenRight: 0, browInnerUp: 0,
};
const EASED_KEYS = Object.keys(REST) as EasedKey[];

/** A motion state at rest, with no face seen yet. */
export function createMotionState(): MotionState {
  return { ...REST, faceFound: false, lastTimestampMs: Number.NaN };
}

/** Advance the displayed values by one rig frame (mutates `s`). */
export function updateMotion(s: MotionState, rig: RigFrame): void {
  if (rig.faceFound) {
    s.headOffsetX = rig.headOffsetX;
    s.headOffsetY = rig.headOffsetY;
    s.headScale = rig.headScale;
    s.headRollRad = rig.headRollRad;
    s.headYawRad = rig.headYawRad;
    s.headPitchRad = rig.headPitchRad;
    s.gazeX = rig.gazeX;
    s.gazeY = rig.gazeY;
    s.mouthStretch = rig.mouthStretch;
    s.mouthShiftX = rig.mouthShiftX;
    s.jawOpen = rig.jawOpen;
    s.mouthSmile = rig.mouthSmile;
    s.mouthFrown = rig.mouthFrown;
    s.mouthPucker = rig.mouthPucker;
    s.mouthFunnel = rig.mouthFunnel;
    s.eyeOpenScreenLeft = rig.eyeOpenScreenLeft;
    s.eyeOpenScreenRight = rig.eyeOpenScreenRight;
    s.browRaiseScreenLeft = rig.browRaiseScreenLeft;
    s.browRaiseScreenRight = rig.browRaiseScreenRight;
    s.browInnerUp = rig.blendshapes.browInnerUp ?? 0;
  } else {
    const dtMs = Number.isNaN(s.lastTimestampMs) ? 0 : Math.min(MAX_EASE_STEP_MS, Math.max(0, rig.timestampMs - s.lastTimestampMs));
    const k = 1 - Math.exp(-dtMs / IDLE_EASE_TAU_MS);
    for (let i = 0; i < EASED_KEYS.length; i++) {
      const key = EASED_KEYS[i];
      s[key] += (REST[key] - s[key]) * k;
    }
  }
  s.faceFound = rig.faceFound;
  s.lastTimestampMs = rig.timestampMs;
}

function clamp(v: number, lo: number, hi: number): number {
  return v < lo ? lo : v > hi ? hi : v;
}

/**
 * Every transform the renderer writes, as SVG matrices [a b c d e f] (x' = a·x + c·y + e,
 * y' = b·x + d·y + f), packed in one Float64Array so a frame allocates nothing.
 */
export const Xf = {
  Body: 0,
  Head: 6,
  Back: 12,
  Features: 18,
  EyeLeft: 24,
  EyeRight: 30,
  BrowLeft: 36,
  BrowRight: 42,
  Mouth: 48,
  Count: 54,
} as const;

/** A buffer for computeTransforms. */
export function createTransformBuffer(): Float64Array {
  return new Float64Array(Xf.Count);
}

function set(out: Float64Array, at: number, a: number, b: number, c: number, d: number, e: number, f: number): void {
  out[at] = a; out[at + 1] = b; out[at + 2] = c; out[at + 3] = d; out[at + 4] = e; out[at + 5] = f;
}

/** Vertical stretch of an eye opened wider than at rest (lids do the rest, this sells "wide"). */
export function eyeWideScale(eyeOpen: number): number {
  return 1 + 0.3 * clamp(eyeOpen - 1, 0, 0.5);
}

/** Fill `out` with the group transforms for motion state `s` on a character with layout `L`. */
export function computeTransforms(s: MotionState, L: CutoutLayout, out: Float64Array): Float64Array {
  const travel = L.headTravelPxPerFaceWidth;
  const lim = MAX_HEAD_OFFSET_FACE_WIDTHS;
  const dx = clamp(s.headOffsetX, -lim, lim) * travel;
  // Rig +y is screen-up; SVG +y is down.
  const dy = -clamp(s.headOffsetY, -lim, lim) * travel;
  const scale = clamp(s.headScale, 0.5, 2);
  const sinYaw = Math.sin(clamp(s.headYawRad, -1.2, 1.2));
  const sinPitch = Math.sin(clamp(s.headPitchRad, -1.2, 1.2));

  // Body: follows the head partly and grows with it about its bottom edge; never rotates.
  const bodyScale = 1 + (scale - 1) * 0.6;
  const bx = L.headPivotX;
  const by = L.viewBoxHeight;
  set(out, Xf.Body, bodyScale, 0, 0, bodyScale, bx - bodyScale * bx + dx * L.bodyFollowX, by - bodyScale * by + dy * L.bodyFollowY);

  // Head: rotate (rig roll + = counter-clockwise on screen, SVG rotation + = clockwise) and scale
  // about the neck, squashed a little with yaw/pitch so turning reads as depth.
  const theta = -s.headRollRad;
  const cos = Math.cos(theta);
  const sin = Math.sin(theta);
  const sx = scale * (1 - 0.08 * Math.abs(sinYaw));
  const sy = scale * (1 - 0.05 * Math.abs(sinPitch));
  const a = cos * sx;
  const b = sin * sx;
  const c = -sin * sy;
  const d = cos * sy;
  const px = L.headPivotX;
  const py = L.headPivotY;
  set(out, Xf.Head, a, b, c, d, px + dx - (a * px + c * py), py + dy - (b * px + d * py));

  // Parallax: features slide towards where the face turns (yaw + = screen-right, pitch + = chin up
  // = features up); ears and hair slide the other way, as if further round the head.
  const p = L.parallaxPx;
  set(out, Xf.Features, 1, 0, 0, 1, sinYaw * p, -sinPitch * p * 0.7);
  set(out, Xf.Back, 1, 0, 0, 1, -sinYaw * p * 0.4, sinPitch * p * 0.3);

  // Eyes: the screen-right eye is the screen-left artwork mirrored.
  set(out, Xf.EyeLeft, 1, 0, 0, eyeWideScale(s.eyeOpenScreenLeft), L.eyeLeftX, L.eyeY);
  set(out, Xf.EyeRight, -1, 0, 0, eyeWideScale(s.eyeOpenScreenRight), L.eyeRightX, L.eyeY);

  const bt = L.browTravelPx;
  set(out, Xf.BrowLeft, 1, 0, 0, 1, L.browLeftX, L.browY - clamp(s.browRaiseScreenLeft, -1, 1) * bt);
  set(out, Xf.BrowRight, -1, 0, 0, 1, L.browRightX, L.browY - clamp(s.browRaiseScreenRight, -1, 1) * bt);

  set(out, Xf.Mouth, 1, 0, 0, 1, L.mouthX + clamp(s.mouthShiftX, -1, 1) * L.mouthShiftPx, L.mouthY);
  return out;
}

/** Lid closure in [0, 1] (0 = lid fully up) for an eye openness. */
export function lidClosure(eyeOpen: number): number {
  return clamp(1 - eyeOpen, 0, 1);
}

/** Vertical scale of a mouth interior with minimum scale `minScale` at jaw opening `jawOpen`. */
export function mouthOpenScale(minScale: number, jawOpen: number): number {
  return minScale + (1 - minScale) * clamp(jawOpen, 0, 1);
}

/** Clamp to [lo, hi] (exported for the renderer's role transforms). */
export { clamp };
