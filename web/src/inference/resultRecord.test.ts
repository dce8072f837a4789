import { describe, expect, it } from 'vitest';
import { restRig } from '../testing/rigFrames';
import type { FrameResult } from './frameResult';
import { toRecord } from './resultRecord';
import { NO_EXPRESSION } from '../classify/decision';

const result = (over: Partial<FrameResult> = {}): FrameResult => ({
  frameId: 3,
  timestampMs: 1000.5,
  sourceTimestampMs: 66.6666667,
  sourceWidthPx: 640,
  sourceHeightPx: 480,
  mode: 'full',
  faceCount: 1,
  faceIndex: 0,
  landmarks: new Float32Array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]),
  blendshapes: new Float32Array(52).fill(0.25),
  transformMatrix: new Float32Array(16),
  headPose: { yawRad: 0.1, pitchRad: 0.2, rollRad: 0.3, translationCm: [1, 2, -40], scale: 1 },
  faceBoxes: [[0, 0, 1, 1]],
  features: null,
  recognition: null,
  canonical: null,
  expression: NO_EXPRESSION,
  rig: restRig({ jawOpen: 0.123456789 }),
  timings: { landmarksMs: 31.2 },
  ...over,
});

describe('toRecord', () => {
  it('writes landmarks as triples, blendshapes by name and the source timestamp', () => {
    const r = toRecord(7, result());
    expect(r.frame).toBe(7);
    expect(r.timestampMs).toBe(66.667);
    expect(r.landmarks).toEqual([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]);
    expect(Object.keys(r.blendshapes!)).toHaveLength(52);
    expect(r.blendshapes!.jawOpen).toBe(0.25);
    expect(r.rig!.jawOpen).toBe(0.123457);
  });

  it('leaves wall-clock timings out so that two runs give identical files', () => {
    expect(JSON.stringify(toRecord(0, result()))).not.toContain('landmarksMs');
    expect(JSON.stringify(toRecord(0, result({ timings: { landmarksMs: 99 } })))).toBe(JSON.stringify(toRecord(0, result())));
  });

  it('writes nulls for a frame without a face', () => {
    const r = toRecord(0, result({ faceCount: 0, faceIndex: -1, landmarks: null, blendshapes: null, headPose: null, transformMatrix: null }));
    expect(r.landmarks).toBeNull();
    expect(r.blendshapes).toBeNull();
    expect(r.headPose).toBeNull();
  });
});
