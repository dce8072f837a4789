/**
 * From tracked face to character rig: rest-pose calibration, smoothing and auto-blink.
 *
 * `deriveRig(state, input, settings) → [nextState, RigFrame]` is a pure reducer: it runs in the
 * tracking worker, in batch mode and in unit tests alike, and the state it returns is the only
 * memory it has (filters, rest pose, auto-blink clock).
 */
import { BLENDSHAPE_COUNT, BLENDSHAPE_NAMES, blendshapeIndex, type BlendshapeName } from '../geometry/blendshapes';
import { LANDMARK_COUNT, LandmarkIndex } from '../geometry/landmarkGroups';
import type { HeadPoseCamera } from '../geometry/pose';
import { DEFAULT_ONE_EURO, oneEuroVectorStep, type OneEuroParams, type OneEuroVectorState } from '../smoothing/oneEuro';
import type { RigFrame } from './rigFrame';

/** One tracked face, as the landmarker reports it (unmirrored camera image). */
export interface TrackedFace {
  /** 478 × (x, y, z), normalised image coordinates (x, y in [0, 1], y down). */
  readonly landmarks: Float32Array;
  /** 52 blendshape scores in BLENDSHAPE_NAMES order. */
  readonly blendshapes: Float32Array;
  /** Decomposed facial transformation matrix; null when the landmarker gave none. */
  readonly pose: HeadPoseCamera | null;
}

/** The performer's resting face, subtracted from every later frame. */
export interface RestPose {
  readonly blendshapes: Float32Array;
  /** Face centre, normalised image coordinates. */
  readonly centreX: number;
  readonly centreY: number;
  /** Face width (cheek to cheek) as a fraction of the image width. */
  readonly faceWidth: number;
  readonly yawRad: number;
  readonly pitchRad: number;
  readonly rollRad: number;
  /** True once the performer pressed "Set rest pose" (false: defaults from the first frames). */
  readonly calibrated: boolean;
}

export interface RigSettings {
  /** Characters mirror the performer (true, the default) or copy the raw camera view. */
  readonly mirror: boolean;
  readonly smoothing: OneEuroParams;
  /** Turn smoothing off entirely (raw channels). */
  readonly smoothingEnabled: boolean;
  /** Head yaw beyond which the far eye is considered untrackable, radians. */
  readonly eyeTrackingMaxYawRad: number;
}

export const DEFAULT_RIG_SETTINGS: RigSettings = {
  mirror: true,
  smoothing: DEFAULT_ONE_EURO,
  smoothingEnabled: true,
  eyeTrackingMaxYawRad: 0.6,
};

/** Frames averaged when the performer sets the rest pose (≈ 0.3 s at 30 fps)… */
export const REST_WINDOW_FRAMES = 10;
/**
 * …but only those of the last REST_WINDOW_MS: on a machine that tracks 2-3 frames a second, ten
 * frames reach back 3-5 s, into whatever the face did before the performer relaxed it.
 */
export const REST_WINDOW_MS = 400;

export interface RigState {
  readonly rest: RestPose | null;
  /** Recent raw faces with their timestamps, newest last, for rest-pose averaging. */
  readonly recent: readonly { readonly face: TrackedFace; readonly timestampMs: number }[];
  readonly channels: OneEuroVectorState | null;
  readonly landmarks: OneEuroVectorState | null;
  /** Auto-blink clock: time the next blink starts, ms. */
  readonly nextBlinkMs: number;
  /** Deterministic pseudo-random state for blink intervals. */
  readonly blinkSeed: number;
  readonly last: RigFrame | null;
}

export const INITIAL_RIG_STATE: RigState = {
  rest: null,
  recent: [],
  channels: null,
  landmarks: null,
  nextBlinkMs: Number.NaN,
  blinkSeed: 12345,
  last: null,
};

const BLINK_DURATION_MS = 160;

function nextSeed(seed: number): number {
  return (Math.imul(seed, 1664525) + 1013904223) >>> 0;
}

/** Auto-blink interval: 2.5–5.5 s, like a relaxed human blink rate. */
function blinkIntervalMs(seed: number): number {
  return 2500 + (seed / 2 ** 32) * 3000;
}

/** Eye openness of the auto-blink generator at time t (1 = open, dips to 0 mid-blink). */
export function autoBlinkOpenness(nextBlinkMs: number, timestampMs: number): number {
  const t = timestampMs - nextBlinkMs;
  if (t < 0 || t > BLINK_DURATION_MS) return 1;
  return Math.abs(1 - (2 * t) / BLINK_DURATION_MS);
}

/** Face centre (normalised image coordinates) and width (fraction of the image width). */
function faceGeometry(landmarks: Float32Array, aspect: number) {
  const l = landmarks;
  const cx = (l[LandmarkIndex.cheekRight * 3] + l[LandmarkIndex.cheekLeft * 3]) / 2;
  const cy = (l[LandmarkIndex.foreheadTop * 3 + 1] + l[LandmarkIndex.chin * 3 + 1]) / 2;
  const width = Math.hypot(
    l[LandmarkIndex.cheekLeft * 3] - l[LandmarkIndex.cheekRight * 3],
    (l[LandmarkIndex.cheekLeft * 3 + 1] - l[LandmarkIndex.cheekRight * 3 + 1]) / aspect,
  );
  return { cx, cy, width };
}

/** Average the recent faces into a rest pose. Throws when nothing has been tracked yet. */
export function restPoseFrom(faces: readonly TrackedFace[], aspect: number, calibrated: boolean): RestPose {
  if (faces.length === 0) throw new Error('No face has been tracked yet: look at the camera, then set the rest pose.');
  const bs = new Float32Array(BLENDSHAPE_COUNT);
  let cx = 0, cy = 0, w = 0, yaw = 0, pitch = 0, roll = 0, posed = 0;
  for (const f of faces) {
    for (let i = 0; i < BLENDSHAPE_COUNT; i++) bs[i] += f.blendshapes[i] / faces.length;
    const g = faceGeometry(f.landmarks, aspect);
    cx += g.cx / faces.length;
    cy += g.cy / faces.length;
    w += g.width / faces.length;
    if (f.pose) {
      yaw += f.pose.yawRad;
      pitch += f.pose.pitchRad;
      roll += f.pose.rollRad;
      posed++;
    }
  }
  return {
    blendshapes: bs,
    centreX: cx,
    centreY: cy,
    faceWidth: w,
    yawRad: posed ? yaw / posed : 0,
    pitchRad: posed ? pitch / posed : 0,
    rollRad: posed ? roll / posed : 0,
    calibrated,
  };
}

/** The faces the rest pose averages: the last REST_WINDOW_FRAMES, within REST_WINDOW_MS of the newest. */
export function restWindow(recent: RigState['recent']): TrackedFace[] {
  const newest = recent.length ? recent[recent.length - 1].timestampMs : 0;
  return recent.filter((r) => newest - r.timestampMs <= REST_WINDOW_MS).map((r) => r.face);
}

/** Set the rest pose from the last frames (restWindow). */
export function calibrateRest(state: RigState, sourceAspect: number): RigState {
  return { ...state, rest: restPoseFrom(restWindow(state.recent), sourceAspect, true), channels: null };
}

/** Forget the performer's rest pose; defaults come back from the next frames. */
export function resetRest(state: RigState): RigState {
  return { ...state, rest: null, channels: null };
}

const clamp = (v: number, lo: number, hi: number) => (v < lo ? lo : v > hi ? hi : v);

/** Blendshape minus its rest value, rescaled so that the full range above rest still reaches 1. */
function relative(score: number, rest: number): number {
  if (rest >= 0.999) return 0;
  return clamp((score - rest) / (1 - rest), 0, 1);
}

// Indices of the scalar channels smoothed together with the blendshapes.
const CH_OFFSET_X = BLENDSHAPE_COUNT;
const CH_OFFSET_Y = CH_OFFSET_X + 1;
const CH_SCALE = CH_OFFSET_Y + 1;
const CH_YAW = CH_SCALE + 1;
const CH_PITCH = CH_YAW + 1;
const CH_ROLL = CH_PITCH + 1;
const CHANNELS = CH_ROLL + 1;

const B = Object.fromEntries(BLENDSHAPE_NAMES.map((n) => [n, blendshapeIndex(n)])) as Record<BlendshapeName, number>;

/** A rig at rest (face found, nothing moved); later fields override. Also the base of test rigs. */
export function restRigFrame(overrides: Partial<RigFrame> = {}): RigFrame {
  const blendshapes = {} as Record<BlendshapeName, number>;
  for (const n of BLENDSHAPE_NAMES) blendshapes[n] = 0;
  return {
    timestampMs: 0,
    faceFound: true,
    headOffsetX: 0,
    headOffsetY: 0,
    headScale: 1,
    headRollRad: 0,
    headYawRad: 0,
    headPitchRad: 0,
    eyeOpenScreenLeft: 1,
    eyeOpenScreenRight: 1,
    autoBlink: false,
    gazeX: 0,
    gazeY: 0,
    jawOpen: 0,
    mouthSmile: 0,
    mouthFrown: 0,
    mouthPucker: 0,
    mouthFunnel: 0,
    mouthStretch: 0,
    mouthShiftX: 0,
    browRaiseScreenLeft: 0,
    browRaiseScreenRight: 0,
    blendshapes,
    landmarksScreen: null,
    sourceAspect: 4 / 3,
    mirrored: true,
    ...overrides,
  };
}

/** No face: the head holds its last pose, the face relaxes, the eyes are left to auto-blink. */
function lostFaceRigFrame(timestampMs: number, sourceAspect: number, last: RigFrame | null): RigFrame {
  return restRigFrame({
    timestampMs,
    faceFound: false,
    autoBlink: true,
    sourceAspect,
    mirrored: last?.mirrored ?? true,
    ...(last
      ? {
          headOffsetX: last.headOffsetX,
          headOffsetY: last.headOffsetY,
          headScale: last.headScale,
          headRollRad: last.headRollRad,
          headYawRad: last.headYawRad,
          headPitchRad: last.headPitchRad,
        }
      : {}),
  });
}

/**
 * One frame of the rig reducer. `face` is null when no face was tracked: the character holds its
 * head pose, relaxes its face and blinks on its own.
 */
export function deriveRig(
  state: RigState,
  face: TrackedFace | null,
  timestampMs: number,
  sourceAspect: number,
  settings: RigSettings = DEFAULT_RIG_SETTINGS,
): [RigState, RigFrame] {
  let blinkSeed = state.blinkSeed;
  let nextBlinkMs = state.nextBlinkMs;
  if (!(nextBlinkMs > timestampMs - BLINK_DURATION_MS) || nextBlinkMs > timestampMs + 10000) {
    // Schedule the next auto-blink (also after a long gap or a clock jump).
    blinkSeed = nextSeed(blinkSeed);
    nextBlinkMs = timestampMs + blinkIntervalMs(blinkSeed);
  }
  const blink = autoBlinkOpenness(nextBlinkMs, timestampMs);

  if (!face || face.landmarks.length < LANDMARK_COUNT * 3 || face.blendshapes.length < BLENDSHAPE_COUNT) {
    const base = lostFaceRigFrame(timestampMs, sourceAspect, state.last);
    const rig: RigFrame = { ...base, eyeOpenScreenLeft: blink, eyeOpenScreenRight: blink };
    // Keep the filters: tracking often returns after a frame or two, and a restart would jump.
    return [{ ...state, nextBlinkMs, blinkSeed, last: rig }, rig];
  }

  const recent = [...state.recent.slice(-(REST_WINDOW_FRAMES - 1)), { face, timestampMs }];
  // Until the performer sets a rest pose, the first frames define head position and size only;
  // their blendshapes are not trusted as "rest" (the performer may not be at rest yet).
  const rest =
    state.rest ??
    (() => {
      const r = restPoseFrom([face], sourceAspect, false);
      return { ...r, blendshapes: new Float32Array(BLENDSHAPE_COUNT), yawRad: 0, pitchRad: 0, rollRad: 0 };
    })();

  const g = faceGeometry(face.landmarks, sourceAspect);
  const mirrorSign = settings.mirror ? -1 : 1;
  const raw = new Float32Array(CHANNELS);
  for (let i = 0; i < BLENDSHAPE_COUNT; i++) raw[i] = relative(face.blendshapes[i], rest.blendshapes[i]);
  const restW = rest.faceWidth > 1e-6 ? rest.faceWidth : g.width || 1;
  // Image x grows to the image's right; a mirror shows that motion towards screen-left.
  raw[CH_OFFSET_X] = (mirrorSign * (g.cx - rest.centreX)) / restW;
  // Image y grows downwards and is a fraction of the height: convert to width units, up positive.
  raw[CH_OFFSET_Y] = -(g.cy - rest.centreY) / sourceAspect / restW;
  raw[CH_SCALE] = g.width / restW;
  if (face.pose) {
    // Camera yaw + = nose to image-right, roll + = CCW in the image: a mirror flips both.
    raw[CH_YAW] = mirrorSign * (face.pose.yawRad - rest.yawRad);
    raw[CH_ROLL] = mirrorSign * (face.pose.rollRad - rest.rollRad);
    // Camera pitch + = nose down; the rig's + is chin up.
    raw[CH_PITCH] = -(face.pose.pitchRad - rest.pitchRad);
  }

  const channels = settings.smoothingEnabled
    ? oneEuroVectorStep(state.channels, raw, timestampMs, settings.smoothing)
    : { values: raw, derivatives: new Float32Array(CHANNELS), timestampMs };
  const c = channels.values;

  const landmarksState = settings.smoothingEnabled
    ? oneEuroVectorStep(state.landmarks, face.landmarks, timestampMs, settings.smoothing)
    : { values: face.landmarks, derivatives: new Float32Array(face.landmarks.length), timestampMs };
  const landmarksScreen = new Float32Array(landmarksState.values);
  if (settings.mirror) for (let i = 0; i < landmarksScreen.length; i += 3) landmarksScreen[i] = 1 - landmarksScreen[i];

  const blendshapes = {} as Record<BlendshapeName, number>;
  for (const n of BLENDSHAPE_NAMES) blendshapes[n] = clamp(c[B[n]], 0, 1);
  const bs = (n: BlendshapeName) => blendshapes[n];

  // Blendshape "Left" is the performer's left. In a mirror the performer's left is on screen-left.
  const perfLeftOnScreenLeft = settings.mirror;
  const eyeOpen = (side: 'Left' | 'Right') =>
    clamp(1 - bs(`eyeBlink${side}`) + 0.5 * bs(`eyeWide${side}`), 0, 1.5);
  const browRaise = (side: 'Left' | 'Right') =>
    clamp((bs('browInnerUp') + bs(`browOuterUp${side}`)) / 2 * 1.6 - bs(`browDown${side}`) * 1.4, -1, 1);

  const eyesTrackable = Math.abs(c[CH_YAW]) < settings.eyeTrackingMaxYawRad;
  let eyeL = eyeOpen(perfLeftOnScreenLeft ? 'Left' : 'Right');
  let eyeR = eyeOpen(perfLeftOnScreenLeft ? 'Right' : 'Left');
  if (!eyesTrackable) eyeL = eyeR = blink;

  // Gaze towards the performer's own right = screen-right in a mirror.
  const gazeToPerformerRight =
    (bs('eyeLookInLeft') + bs('eyeLookOutRight') - bs('eyeLookOutLeft') - bs('eyeLookInRight')) / 2;
  const gazeUp = (bs('eyeLookUpLeft') + bs('eyeLookUpRight') - bs('eyeLookDownLeft') - bs('eyeLookDownRight')) / 2;
  const mouthToPerformerRight = bs('mouthRight') - bs('mouthLeft');

  const rig: RigFrame = {
    timestampMs,
    faceFound: true,
    headOffsetX: c[CH_OFFSET_X],
    headOffsetY: c[CH_OFFSET_Y],
    headScale: c[CH_SCALE],
    headRollRad: c[CH_ROLL],
    headYawRad: c[CH_YAW],
    headPitchRad: c[CH_PITCH],
    eyeOpenScreenLeft: eyeL,
    eyeOpenScreenRight: eyeR,
    autoBlink: !eyesTrackable,
    gazeX: clamp((settings.mirror ? 1 : -1) * gazeToPerformerRight * 1.5, -1, 1),
    gazeY: clamp(gazeUp * 1.5, -1, 1),
    jawOpen: bs('jawOpen'),
    mouthSmile: (bs('mouthSmileLeft') + bs('mouthSmileRight')) / 2,
    mouthFrown: (bs('mouthFrownLeft') + bs('mouthFrownRight')) / 2,
    mouthPucker: bs('mouthPucker'),
    mouthFunnel: bs('mouthFunnel'),
    mouthStretch: (bs('mouthStretchLeft') + bs('mouthStretchRight')) / 2,
    mouthShiftX: clamp((settings.mirror ? 1 : -1) * mouthToPerformerRight, -1, 1),
    browRaiseScreenLeft: browRaise(perfLeftOnScreenLeft ? 'Left' : 'Right'),
    browRaiseScreenRight: browRaise(perfLeftOnScreenLeft ? 'Right' : 'Left'),
    blendshapes,
    landmarksScreen,
    sourceAspect,
    mirrored: settings.mirror,
  };
  return [{ rest: state.rest ?? rest, recent, channels, landmarks: landmarksState, nextBlinkMs, blinkSeed, last: rig }, rig];
}
