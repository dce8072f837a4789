import { describe, expect, it } from 'vitest';
import { BLENDSHAPE_NAMES } from '../geometry/blendshapes';
import { DEFAULT_RIG_SETTINGS, INITIAL_RIG_STATE, deriveRig } from '../rig/rig';
import { createRigScratch, frameIndexAt, labelAt, rigFrameAt } from './playback';
import { makeTestTake } from './testTake';
import { validateTake } from './validate';

describe('makeTestTake', () => {
  it('is a valid take (the format validator accepts it unchanged)', () => {
    const take = makeTestTake({ frames: 12, noFaceFrames: [5] });
    expect(validateTake(JSON.parse(JSON.stringify(take)))).toEqual(take);
  });
});

describe('frameIndexAt', () => {
  const take = makeTestTake({ frames: 10, fps: 10 }); // tMs 0, 100, …, 900
  it('finds the last frame at or before t', () => {
    expect(frameIndexAt(take, 0)).toBe(0);
    expect(frameIndexAt(take, 99.9)).toBe(0);
    expect(frameIndexAt(take, 100)).toBe(1);
    expect(frameIndexAt(take, 450)).toBe(4);
    expect(frameIndexAt(take, 900)).toBe(9);
    expect(frameIndexAt(take, 5000)).toBe(9);
  });
  it('clamps before the start and answers -1 for an empty take', () => {
    expect(frameIndexAt(take, -50)).toBe(0);
    expect(frameIndexAt(take, Number.NaN)).toBe(0);
    expect(frameIndexAt({ frames: [] }, 10)).toBe(-1);
  });
  it('agrees with a linear scan on uneven frame times', () => {
    const base = makeTestTake({ frames: 50, fps: 30 });
    const frames = base.frames.map((f, i) => ({ ...f, tMs: i * 20 + (i % 3) * 7 }));
    for (let t = -5; t < 1100; t += 3) {
      let expected = 0;
      frames.forEach((f, i) => {
        if (f.tMs <= t) expected = i;
      });
      expect(frameIndexAt({ frames }, t)).toBe(expected);
    }
  });
});

describe('rigFrameAt', () => {
  it('rebuilds landmarksScreen exactly as the live rig mirrors landmarks', () => {
    const take = makeTestTake({ frames: 5 });
    const f = take.frames[3];
    // The live rig with smoothing off produces landmarksScreen from the same landmarks.
    const [, live] = deriveRig(
      INITIAL_RIG_STATE,
      { landmarks: Float32Array.from(f.landmarks!), blendshapes: Float32Array.from(f.blendshapes!), pose: null },
      f.tMs,
      4 / 3,
      { ...DEFAULT_RIG_SETTINGS, smoothingEnabled: false },
    );
    const rig = rigFrameAt(take, 3);
    expect(Array.from(rig.landmarksScreen!)).toEqual(Array.from(live.landmarksScreen!));
    expect(rig.timestampMs).toBe(f.tMs);
    expect(rig.jawOpen).toBe(f.rig!.jawOpen);
    expect(rig.mirrored).toBe(true);
  });

  it('keeps x as recorded when the take was not mirrored', () => {
    const take = makeTestTake({ frames: 3, mirrored: false });
    const rig = rigFrameAt(take, 1);
    expect(rig.landmarksScreen![0]).toBeCloseTo(take.frames[1].landmarks![0], 6);
    expect(rig.mirrored).toBe(false);
  });

  it('names the 52 calibrated blendshapes and reuses its buffers', () => {
    const take = makeTestTake({ frames: 40 });
    const scratch = createRigScratch();
    const a = rigFrameAt(take, 30, scratch);
    expect(Object.keys(a.blendshapes)).toEqual([...BLENDSHAPE_NAMES]);
    expect(a.blendshapes.jawOpen).toBe(take.frames[30].rigBlendshapes![BLENDSHAPE_NAMES.indexOf('jawOpen')]);
    const b = rigFrameAt(take, 0, scratch);
    expect(b.landmarksScreen).toBe(a.landmarksScreen);
    expect(b.blendshapes).toBe(a.blendshapes);
    expect(b.blendshapes.jawOpen).toBe(0);
  });

  it('a frame without a face holds the last head pose with the face relaxed', () => {
    const take = makeTestTake({ frames: 40, noFaceFrames: [30, 31] });
    const rig = rigFrameAt(take, 31);
    expect(rig.faceFound).toBe(false);
    expect(rig.landmarksScreen).toBeNull();
    expect(rig.headYawRad).toBe(take.frames[29].rig!.headYawRad);
    expect(rig.jawOpen).toBe(0);
    expect(rig.blendshapes.jawOpen).toBe(0);
    expect(rig.autoBlink).toBe(true);
  });

  it('throws outside the take', () => {
    expect(() => rigFrameAt(makeTestTake({ frames: 2 }), 2)).toThrow('frame 2 is outside this take (it has 2 frames)');
  });
});

describe('labelAt', () => {
  const take = makeTestTake({ frames: 30, fps: 30 }); // 0..1000 ms; neutral [0, 500), joy [500, 1000]
  it('reads the segment covering t, the end included', () => {
    expect(labelAt(take, 0)).toBe('neutral');
    expect(labelAt(take, 499)).toBe('neutral');
    expect(labelAt(take, 500)).toBe('joy');
    expect(labelAt(take, 1000)).toBe('joy');
    expect(labelAt(take, 1001)).toBeNull();
    expect(labelAt(take, -1)).toBeNull();
  });
});
