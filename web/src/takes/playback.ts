/**
 * Reading a take back frame by frame: which frame shows at a time, the full RigFrame characters
 * render from, and the expression label the track gives. Used by the live replay (player.ts) and
 * by every export (export/). Pure: no DOM, no three.js.
 */
import { BLENDSHAPE_NAMES, type BlendshapeName } from '../geometry/blendshapes';
import { LANDMARK_COUNT } from '../geometry/landmarkGroups';
import { restRigFrame } from '../rig/rig';
import type { RigFrame } from '../rig/rigFrame';
import type { ExpressionTrack, Take, TakeFrame, TakeRig } from './format';
import { segmentAt } from './track';

/**
 * Index of the frame showing at `tMs` (ms from the take's start): the last frame at or before it;
 * 0 before the first frame, the last frame after the end, -1 for a take with no frames.
 */
export function frameIndexAt(take: Pick<Take, 'frames'>, tMs: number): number {
  const frames = take.frames;
  const n = frames.length;
  if (n === 0) return -1;
  if (!(tMs >= frames[0].tMs)) return 0; // also NaN
  let lo = 0;
  let hi = n - 1;
  // Invariant: frames[lo].tMs <= tMs; the answer is in [lo, hi].
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (frames[mid].tMs <= tMs) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/**
 * Buffers a RigFrame is rebuilt into. A RigFrame from rigFrameAt shares them, so it is valid
 * until the next call with the same scratch: keep one scratch per consumer (replay, each export).
 */
export interface RigScratch {
  readonly landmarksScreen: Float32Array;
  readonly blendshapes: Record<BlendshapeName, number>;
}

export function createRigScratch(): RigScratch {
  const blendshapes = {} as Record<BlendshapeName, number>;
  for (const n of BLENDSHAPE_NAMES) blendshapes[n] = 0;
  return { landmarksScreen: new Float32Array(LANDMARK_COUNT * 3), blendshapes };
}

const sharedScratch = createRigScratch();

/** The nearest earlier frame that carries a rig, so a lost face holds the last head pose (as live). */
function lastRigBefore(frames: readonly TakeFrame[], i: number): TakeRig | null {
  for (let j = i - 1; j >= 0; j--) if (frames[j].rig) return frames[j].rig;
  return null;
}

/**
 * The RigFrame of frame `i`, as the live session rendered it: `timestampMs` = the frame's tMs,
 * `landmarksScreen` rebuilt from the unmirrored landmarks exactly as rig/rig.ts does
 * (x → 1 − x when the rig is mirrored), `blendshapes` from `rigBlendshapes` by BLENDSHAPE_NAMES.
 * A frame without a rig (no face) holds the previous frame's head pose with the face relaxed and
 * `faceFound` false, like the live rig. Throws on an index outside the take.
 */
export function rigFrameAt(take: Pick<Take, 'frames'>, i: number, scratch: RigScratch = sharedScratch): RigFrame {
  const frame = take.frames[i];
  if (!frame) throw new Error(`frame ${i} is outside this take (it has ${take.frames.length} frames)`);
  const bs = scratch.blendshapes;
  const scores = frame.rigBlendshapes;
  for (let k = 0; k < BLENDSHAPE_NAMES.length; k++) bs[BLENDSHAPE_NAMES[k]] = scores ? (scores[k] ?? 0) : 0;

  const rig = frame.rig;
  if (!rig || !frame.face) {
    const held = rig ?? lastRigBefore(take.frames, i);
    return restRigFrame({
      timestampMs: frame.tMs,
      faceFound: false,
      autoBlink: true,
      blendshapes: bs,
      landmarksScreen: null,
      ...(held
        ? {
            headOffsetX: held.headOffsetX,
            headOffsetY: held.headOffsetY,
            headScale: held.headScale,
            headRollRad: held.headRollRad,
            headYawRad: held.headYawRad,
            headPitchRad: held.headPitchRad,
            sourceAspect: held.sourceAspect,
            mirrored: held.mirrored,
          }
        : {}),
    });
  }

  let landmarksScreen: Float32Array | null = null;
  const lm = frame.landmarks;
  if (lm && lm.length >= LANDMARK_COUNT * 3) {
    landmarksScreen = scratch.landmarksScreen;
    const n = LANDMARK_COUNT * 3;
    if (rig.mirrored) {
      for (let k = 0; k < n; k += 3) {
        // fround first: rig.ts mirrors the float32 value, and the replay must match it bit for bit.
        landmarksScreen[k] = 1 - Math.fround(lm[k]);
        landmarksScreen[k + 1] = lm[k + 1];
        landmarksScreen[k + 2] = lm[k + 2];
      }
    } else {
      for (let k = 0; k < n; k++) landmarksScreen[k] = lm[k];
    }
  }
  return {
    timestampMs: frame.tMs,
    faceFound: rig.faceFound,
    headOffsetX: rig.headOffsetX,
    headOffsetY: rig.headOffsetY,
    headScale: rig.headScale,
    headRollRad: rig.headRollRad,
    headYawRad: rig.headYawRad,
    headPitchRad: rig.headPitchRad,
    eyeOpenScreenLeft: rig.eyeOpenScreenLeft,
    eyeOpenScreenRight: rig.eyeOpenScreenRight,
    autoBlink: rig.autoBlink,
    gazeX: rig.gazeX,
    gazeY: rig.gazeY,
    jawOpen: rig.jawOpen,
    mouthSmile: rig.mouthSmile,
    mouthFrown: rig.mouthFrown,
    mouthPucker: rig.mouthPucker,
    mouthFunnel: rig.mouthFunnel,
    mouthStretch: rig.mouthStretch,
    mouthShiftX: rig.mouthShiftX,
    browRaiseScreenLeft: rig.browRaiseScreenLeft,
    browRaiseScreenRight: rig.browRaiseScreenRight,
    blendshapes: bs,
    landmarksScreen,
    sourceAspect: rig.sourceAspect,
    mirrored: rig.mirrored,
    ...(rig.retarget ? { retarget: rig.retarget } : {}),
  };
}

/**
 * The track's label at `tMs`: the segment with startMs ≤ t < endMs (the last segment also owns
 * its end, so t = durationMs has a label); null when the track has no segment there.
 */
export function labelAt(take: { readonly track: ExpressionTrack }, tMs: number): string | null {
  const segs = take.track.segments;
  const i = segmentAt(take.track, tMs);
  if (i < 0) return null;
  const s = segs[i];
  return tMs < s.endMs || (i === segs.length - 1 && tMs === s.endMs) ? s.label : null;
}
