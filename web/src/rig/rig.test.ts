import { describe, expect, it } from 'vitest';
import { seededRandom } from '../testing/random';
import { BLENDSHAPE_COUNT, blendshapeIndex, type BlendshapeName } from '../geometry/blendshapes';
import { LANDMARK_COUNT, LandmarkIndex } from '../geometry/landmarkGroups';
import { DEFAULT_RIG_SETTINGS, INITIAL_RIG_STATE, calibrateRest, deriveRig, resetRest, type RigState, type TrackedFace } from './rig';

const ASPECT = 4 / 3;

/** A face whose key landmarks sit at a centre and width (fractions of the image). */
function face(opts: { cx?: number; cy?: number; width?: number; bs?: Partial<Record<BlendshapeName, number>>; yawRad?: number; rollRad?: number } = {}): TrackedFace {
  const { cx = 0.5, cy = 0.5, width = 0.3 } = opts;
  const lm = new Float32Array(LANDMARK_COUNT * 3);
  for (let i = 0; i < LANDMARK_COUNT; i++) {
    lm[i * 3] = cx;
    lm[i * 3 + 1] = cy;
  }
  lm[LandmarkIndex.cheekRight * 3] = cx - width / 2;
  lm[LandmarkIndex.cheekLeft * 3] = cx + width / 2;
  lm[LandmarkIndex.foreheadTop * 3 + 1] = cy - 0.2;
  lm[LandmarkIndex.chin * 3 + 1] = cy + 0.2;
  const blendshapes = new Float32Array(BLENDSHAPE_COUNT);
  for (const [n, v] of Object.entries(opts.bs ?? {})) blendshapes[blendshapeIndex(n)] = v!;
  return {
    landmarks: lm,
    blendshapes,
    pose: { yawRad: opts.yawRad ?? 0, pitchRad: 0, rollRad: opts.rollRad ?? 0, translationCm: [0, 0, -50], scale: 1 },
  };
}

const raw = { ...DEFAULT_RIG_SETTINGS, smoothingEnabled: false };

function run(frames: TrackedFace[], settings = raw, state: RigState = INITIAL_RIG_STATE) {
  let s = state;
  let rig;
  frames.forEach((f, i) => {
    [s, rig] = deriveRig(s, f, (i + 1) * 33, ASPECT, settings);
  });
  return { state: s, rig: rig! };
}

describe('deriveRig', () => {
  it('reports the face at rest as rest', () => {
    const { rig } = run([face(), face()]);
    expect(rig.faceFound).toBe(true);
    expect(rig.headOffsetX).toBeCloseTo(0, 6);
    expect(rig.headScale).toBeCloseTo(1, 6);
    expect(rig.jawOpen).toBe(0);
  });

  it('mirrors horizontal head motion: moving to the image right moves the character to screen-left', () => {
    const { rig } = run([face({ cx: 0.5 }), face({ cx: 0.6 })]);
    expect(rig.headOffsetX).toBeCloseTo(-0.1 / 0.3, 4);
    const unmirrored = run([face({ cx: 0.5 }), face({ cx: 0.6 })], { ...raw, mirror: false }).rig;
    expect(unmirrored.headOffsetX).toBeCloseTo(0.1 / 0.3, 4);
  });

  it('moves up when the face moves up in the image', () => {
    const { rig } = run([face({ cy: 0.5 }), face({ cy: 0.4 })]);
    expect(rig.headOffsetY).toBeGreaterThan(0);
  });

  it('scales with apparent face size', () => {
    expect(run([face({ width: 0.3 }), face({ width: 0.45 })]).rig.headScale).toBeCloseTo(1.5, 4);
  });

  it('tells characters whether it mirrors, for those that read performer-sided blendshapes', () => {
    expect(run([face()]).rig.mirrored).toBe(true);
    expect(run([face()], { ...raw, mirror: false }).rig.mirrored).toBe(false);
  });

  it('flips roll and yaw in a mirror and keeps them otherwise', () => {
    const mirrored = run([face(), face({ rollRad: 0.2, yawRad: 0.1 })]).rig;
    expect(mirrored.headRollRad).toBeCloseTo(-0.2, 5);
    expect(mirrored.headYawRad).toBeCloseTo(-0.1, 5);
    const plain = run([face(), face({ rollRad: 0.2, yawRad: 0.1 })], { ...raw, mirror: false }).rig;
    expect(plain.headRollRad).toBeCloseTo(0.2, 5);
  });

  it('subtracts the calibrated rest pose and rescales the remaining range', () => {
    const restFace = face({ bs: { jawOpen: 0.2, mouthSmileLeft: 0.9, mouthSmileRight: 0.9 } });
    let { state } = run(Array.from({ length: 10 }, () => restFace));
    state = calibrateRest(state, ASPECT);
    expect(state.rest!.calibrated).toBe(true);
    const [, rig] = deriveRig(state, face({ bs: { jawOpen: 0.6, mouthSmileLeft: 0.9, mouthSmileRight: 0.9 } }), 1000, ASPECT, raw);
    expect(rig.jawOpen).toBeCloseTo(0.5, 5);
    expect(rig.mouthSmile).toBeCloseTo(0, 5);
    // Reset brings raw blendshapes back.
    const [, after] = deriveRig(resetRest(state), face({ bs: { jawOpen: 0.6 } }), 1033, ASPECT, raw);
    expect(after.jawOpen).toBeCloseTo(0.6, 5);
  });

  it('takes the rest pose from the last 0.4 s only, however few frames a slow machine tracked in it', () => {
    // Two frames a second: a frown three seconds ago, then the relaxed face.
    let s = INITIAL_RIG_STATE;
    const frames = [...Array.from({ length: 8 }, () => face({ bs: { browDownLeft: 0.8 } })), face({ bs: { browDownLeft: 0.1 } })];
    frames.forEach((f, i) => ([s] = deriveRig(s, f, 500 * (i + 1), ASPECT, raw)));
    expect(calibrateRest(s, ASPECT).rest!.blendshapes[blendshapeIndex('browDownLeft')]).toBeCloseTo(0.1, 5);
    // At 30 fps the same window holds the last ten frames, averaged.
    let fast = INITIAL_RIG_STATE;
    Array.from({ length: 10 }, (_, i) => face({ bs: { browDownLeft: i < 5 ? 0.2 : 0.4 } })).forEach((f, i) => ([fast] = deriveRig(fast, f, 33 * (i + 1), ASPECT, raw)));
    expect(calibrateRest(fast, ASPECT).rest!.blendshapes[blendshapeIndex('browDownLeft')]).toBeCloseTo(0.3, 5);
  });

  it('refuses to calibrate before any face was tracked, with a message', () => {
    expect(() => calibrateRest(INITIAL_RIG_STATE, ASPECT)).toThrow(/No face/);
  });

  it('puts the performer\'s left eye on screen-left in a mirror', () => {
    const { rig } = run([face({ bs: { eyeBlinkLeft: 1 } })]);
    expect(rig.eyeOpenScreenLeft).toBeCloseTo(0, 5);
    expect(rig.eyeOpenScreenRight).toBeCloseTo(1, 5);
  });

  it('moves the mouth towards screen-left when the performer moves it to their left (mirror)', () => {
    // MediaPipe's mouthLeft is the performer's own left (checked on the generated performance,
    // whose mouth_left moves the mouth to the image's right).
    expect(run([face({ bs: { mouthLeft: 0.6 } })]).rig.mouthShiftX).toBeCloseTo(-0.6, 5);
    expect(run([face({ bs: { mouthLeft: 0.6 } })], { ...raw, mirror: false }).rig.mouthShiftX).toBeCloseTo(0.6, 5);
  });

  it('holds the head and blinks on its own when the face is lost', () => {
    let { state } = run([face(), face({ cx: 0.6 })]);
    let minOpen = 1;
    let rig;
    for (let t = 100; t < 7000; t += 33) {
      [state, rig] = deriveRig(state, null, t, ASPECT, raw);
      expect(rig.faceFound).toBe(false);
      expect(rig.autoBlink).toBe(true);
      expect(rig.headOffsetX).toBeCloseTo(-0.1 / 0.3, 4);
      minOpen = Math.min(minOpen, rig.eyeOpenScreenLeft);
    }
    expect(minOpen).toBeLessThan(0.3);
  });

  it('switches to auto-blink when the head turns too far for the eyes to be tracked', () => {
    const { rig } = run([face(), face({ yawRad: 0.9, bs: { eyeBlinkLeft: 1, eyeBlinkRight: 1 } })]);
    expect(rig.autoBlink).toBe(true);
  });

  it('smooths jitter at rest (seeded noise) and does not mutate its input state', () => {
    const rand = seededRandom(3);
    let s = INITIAL_RIG_STATE;
    const raws: number[] = [];
    const outs: number[] = [];
    for (let i = 0; i < 200; i++) {
      const j = 0.3 + (rand() - 0.5) * 0.04;
      const before = s;
      const frozen = JSON.stringify({ rest: before.rest, n: before.recent.length });
      let rig;
      [s, rig] = deriveRig(s, face({ bs: { jawOpen: j } }), i * 33, ASPECT, DEFAULT_RIG_SETTINGS);
      expect(JSON.stringify({ rest: before.rest, n: before.recent.length })).toBe(frozen);
      if (i > 30) {
        raws.push(j);
        outs.push(rig.jawOpen);
      }
    }
    const sd = (xs: number[]) => {
      const m = xs.reduce((a, b) => a + b) / xs.length;
      return Math.sqrt(xs.reduce((a, b) => a + (b - m) ** 2, 0) / xs.length);
    };
    expect(sd(outs)).toBeLessThan(sd(raws) / 3);
  });

  it('mirrors landmarks into screen orientation', () => {
    const f = face({ cx: 0.3 });
    const { rig } = run([f]);
    expect(rig.landmarksScreen![LandmarkIndex.cheekRight * 3]).toBeCloseTo(1 - (0.3 - 0.15), 5);
  });
});
