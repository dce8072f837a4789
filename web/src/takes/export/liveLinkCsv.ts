/**
 * A take as the CSV Apple-ARKit animators get from Epic's Live Link Face app: one row per frame,
 * `Timecode,BlendShapeCount,` then 52 ARKit blendshapes, head yaw/pitch/roll and both eyes'
 * yaw/pitch/roll (61 values; BlendShapeCount is 61, as the app writes it).
 *
 * Mapping (documented choices, not guesses left implicit):
 * - Blendshapes: MediaPipe's camelCase name with a capital first letter (`jawOpen` → `JawOpen`).
 *   Both speak the performer's own sides, so Left stays Left. MediaPipe's `_neutral` has no column;
 *   ARKit's `TongueOut` has no MediaPipe score and is written 0. Values are the rest-calibrated
 *   scores the characters used (`rigBlendshapes`), or the landmarker's raw scores with
 *   `values: 'raw'`.
 * - Head: the camera-space head pose (`headPose`, radians). ARKit's face anchor has +x towards the
 *   face's own left, +y up, +z out of the face: yaw + turns the nose to the performer's left (the
 *   image's right), pitch + tips the nose down, roll + turns counter-clockwise as the camera sees
 *   it — the same signs as headPose, so the angles are copied unchanged.
 * - Eyes: from the eyeLook* scores with the head's sign conventions: yaw = (look towards the
 *   performer's left − towards their right) × 0.5 rad (≈ 29° at a full score, about the eye's
 *   range), pitch = (down − up) × 0.4 rad; roll is 0 (eyes do not roll).
 * - Timecode `HH:MM:SS:FF.fff`, as the app writes it: the time of day of the take's start
 *   (createdAt, local time) plus the frame's tMs, with FF the frame within the second at the
 *   take's nominal rate (fps rounded) and .fff the fraction of a frame.
 * - Frames with no face repeat the previous row's values (the app keeps its last pose when
 *   tracking drops); before the first face they are 0.
 */
import { BLENDSHAPE_NAMES, blendshapeIndex } from '../../geometry/blendshapes';
import type { Take } from '../format';
import { Pace } from './chunks';

/** ARKit blendshape columns in Live Link Face's order. */
export const LIVE_LINK_BLENDSHAPES = [
  'EyeBlinkLeft', 'EyeLookDownLeft', 'EyeLookInLeft', 'EyeLookOutLeft', 'EyeLookUpLeft', 'EyeSquintLeft',
  'EyeWideLeft', 'EyeBlinkRight', 'EyeLookDownRight', 'EyeLookInRight', 'EyeLookOutRight', 'EyeLookUpRight',
  'EyeSquintRight', 'EyeWideRight', 'JawForward', 'JawRight', 'JawLeft', 'JawOpen', 'MouthClose', 'MouthFunnel',
  'MouthPucker', 'MouthRight', 'MouthLeft', 'MouthSmileLeft', 'MouthSmileRight', 'MouthFrownLeft',
  'MouthFrownRight', 'MouthDimpleLeft', 'MouthDimpleRight', 'MouthStretchLeft', 'MouthStretchRight',
  'MouthRollLower', 'MouthRollUpper', 'MouthShrugLower', 'MouthShrugUpper', 'MouthPressLeft', 'MouthPressRight',
  'MouthLowerDownLeft', 'MouthLowerDownRight', 'MouthUpperUpLeft', 'MouthUpperUpRight', 'BrowDownLeft',
  'BrowDownRight', 'BrowInnerUp', 'BrowOuterUpLeft', 'BrowOuterUpRight', 'CheekPuff', 'CheekSquintLeft',
  'CheekSquintRight', 'NoseSneerLeft', 'NoseSneerRight', 'TongueOut',
] as const;

export const LIVE_LINK_POSE_COLUMNS = [
  'HeadYaw', 'HeadPitch', 'HeadRoll', 'LeftEyeYaw', 'LeftEyePitch', 'LeftEyeRoll', 'RightEyeYaw', 'RightEyePitch', 'RightEyeRoll',
] as const;

/** Values per row after Timecode and BlendShapeCount (the count the app writes). */
export const LIVE_LINK_VALUE_COUNT = LIVE_LINK_BLENDSHAPES.length + LIVE_LINK_POSE_COLUMNS.length;

export const LIVE_LINK_HEADER = ['Timecode', 'BlendShapeCount', ...LIVE_LINK_BLENDSHAPES, ...LIVE_LINK_POSE_COLUMNS].join(',');

/** Eye rotation at a full eyeLook score, radians. */
export const EYE_YAW_RANGE_RAD = 0.5;
export const EYE_PITCH_RANGE_RAD = 0.4;

/** Index into BLENDSHAPE_NAMES for each column (-1: no MediaPipe score, written 0). */
const SOURCE_INDEX = LIVE_LINK_BLENDSHAPES.map((c) => blendshapeIndex(c[0].toLowerCase() + c.slice(1)));

export interface LiveLinkCsvOptions {
  /** 'calibrated' (default): the rest-calibrated scores the characters used; 'raw': the landmarker's. */
  readonly values?: 'calibrated' | 'raw';
  /** Time of day of the first frame, ms since midnight; default: createdAt in local time. */
  readonly startTimeOfDayMs?: number;
}

const pad2 = (v: number) => (v < 10 ? `0${v}` : String(v));

/** `HH:MM:SS:FF.fff` for `timeOfDayMs` at `fps` frames per second (wraps at midnight). */
export function liveLinkTimecode(timeOfDayMs: number, fps: number): string {
  const rate = Math.max(1, Math.round(fps));
  const dayMs = 86_400_000;
  const t = ((timeOfDayMs % dayMs) + dayMs) % dayMs;
  const wholeS = Math.floor(t / 1000);
  const frames = ((t - wholeS * 1000) / 1000) * rate;
  // Round the fraction first so 29.9996 frames prints as the next second's frame 0, not "29.1000".
  let ff = Math.floor(frames);
  let frac = Math.round((frames - ff) * 1000);
  let s = wholeS;
  if (frac === 1000) {
    frac = 0;
    ff++;
  }
  if (ff >= rate) {
    ff = 0;
    s = (s + 1) % 86400;
  }
  const h = Math.floor(s / 3600);
  const m = Math.floor((s % 3600) / 60);
  return `${pad2(h)}:${pad2(m)}:${pad2(s % 60)}:${pad2(ff)}.${String(frac).padStart(3, '0')}`;
}

function localTimeOfDayMs(iso: string): number {
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return 0;
  return ((d.getHours() * 60 + d.getMinutes()) * 60 + d.getSeconds()) * 1000 + d.getMilliseconds();
}

/** A number as the CSV writes it: up to 6 decimals, no exponent, no trailing zeros. */
function num(v: number): string {
  if (!Number.isFinite(v)) return '0';
  const r = Math.round(v * 1e6) / 1e6;
  return r === 0 ? '0' : String(r);
}

/** The whole CSV text (header + one row per frame, "\n" line ends, trailing newline). */
export async function liveLinkCsv(take: Take, options: LiveLinkCsvOptions = {}, pace: Pace = new Pace()): Promise<string> {
  const useRaw = options.values === 'raw';
  const start = options.startTimeOfDayMs ?? localTimeOfDayMs(take.createdAt);
  const lines: string[] = [LIVE_LINK_HEADER];
  const values = new Array<number>(LIVE_LINK_VALUE_COUNT).fill(0);
  const look = (name: (typeof BLENDSHAPE_NAMES)[number]) => blendshapeIndex(name);
  const L = {
    inL: look('eyeLookInLeft'), outL: look('eyeLookOutLeft'), upL: look('eyeLookUpLeft'), downL: look('eyeLookDownLeft'),
    inR: look('eyeLookInRight'), outR: look('eyeLookOutRight'), upR: look('eyeLookUpRight'), downR: look('eyeLookDownRight'),
  };
  const nb = LIVE_LINK_BLENDSHAPES.length;
  const frames = take.frames;
  for (let i = 0; i < frames.length; i++) {
    const f = frames[i];
    const scores = useRaw ? f.blendshapes : (f.rigBlendshapes ?? f.blendshapes);
    if (f.face && scores) {
      for (let c = 0; c < nb; c++) values[c] = SOURCE_INDEX[c] >= 0 ? (scores[SOURCE_INDEX[c]] ?? 0) : 0;
      if (f.headPose) {
        values[nb] = f.headPose.yawRad;
        values[nb + 1] = f.headPose.pitchRad;
        values[nb + 2] = f.headPose.rollRad;
      }
      // The left eye looks to the performer's left when it looks out; the right eye when it looks in.
      values[nb + 3] = (scores[L.outL] - scores[L.inL]) * EYE_YAW_RANGE_RAD;
      values[nb + 4] = (scores[L.downL] - scores[L.upL]) * EYE_PITCH_RANGE_RAD;
      values[nb + 5] = 0;
      values[nb + 6] = (scores[L.inR] - scores[L.outR]) * EYE_YAW_RANGE_RAD;
      values[nb + 7] = (scores[L.downR] - scores[L.upR]) * EYE_PITCH_RANGE_RAD;
      values[nb + 8] = 0;
    }
    let line = `${liveLinkTimecode(start + f.tMs, take.fps)},${LIVE_LINK_VALUE_COUNT}`;
    for (let c = 0; c < values.length; c++) line += `,${num(values[c])}`;
    lines.push(line);
    if ((i & 15) === 15) await pace.step(i / frames.length);
  }
  return `${lines.join('\n')}\n`;
}
