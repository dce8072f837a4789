import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { DEFAULT_RIG_SETTINGS } from '../rig/rig';
import { BLENDSHAPE_COUNT, blendshapeIndex } from '../geometry/blendshapes';
import { LANDMARK_COUNT, LandmarkIndex } from '../geometry/landmarkGroups';
import { composeFaceMatrix } from '../geometry/pose';
import { INITIAL_PIPELINE_STATE, nextTimestamp, processFrame, setRestPose, type LandmarkSource, type RawFaces } from './pipeline';

function faceAt(cx: number, width: number, jaw = 0) {
  const lm = new Float32Array(LANDMARK_COUNT * 3);
  for (let i = 0; i < LANDMARK_COUNT; i++) {
    lm[i * 3] = cx + (((i * 37) % 11) / 11 - 0.5) * width;
    lm[i * 3 + 1] = 0.5 + (((i * 53) % 13) / 13 - 0.5) * width;
  }
  lm[LandmarkIndex.cheekRight * 3] = cx - width / 2;
  lm[LandmarkIndex.cheekLeft * 3] = cx + width / 2;
  const bs = new Float32Array(BLENDSHAPE_COUNT);
  bs[blendshapeIndex('jawOpen')] = jaw;
  return { lm, bs, m: composeFaceMatrix({ yawRad: 0, pitchRad: 0, rollRad: 0, translationCm: [0, 0, -50] }) };
}

/** A landmark source replaying scripted faces and recording the timestamps it was given. */
class ScriptedSource implements LandmarkSource {
  readonly timestamps: number[] = [];
  constructor(private readonly script: (t: number) => RawFaces) {}
  detect(_image: ImageData, timestampMs: number): RawFaces {
    this.timestamps.push(timestampMs);
    return this.script(timestampMs);
  }
}

const image = { width: 640, height: 480 } as ImageData;
const input = (frameId: number, sourceTimestampMs: number) => ({
  frameId,
  image,
  sourceTimestampMs,
  mode: 'full' as const,
  faceSelection: 'largest' as const,
  rigSettings: DEFAULT_RIG_SETTINGS,
});

describe('processFrame', () => {
  it('keeps landmarker timestamps strictly increasing when a file loops', () => {
    const src = new ScriptedSource(() => ({ landmarks: [], blendshapes: [], matrices: [] }));
    let s = INITIAL_PIPELINE_STATE;
    const times = [0, 33, 66, 99, 0, 33, 33, 66];
    times.forEach((t, i) => {
      [s] = processFrame(s, input(i, t), { landmarker: src });
    });
    for (let i = 1; i < src.timestamps.length; i++) expect(src.timestamps[i]).toBeGreaterThan(src.timestamps[i - 1]);
  });

  it('tracks the largest face and reports the crowd', () => {
    const a = faceAt(0.25, 0.1);
    const b = faceAt(0.7, 0.3, 0.8);
    const src = new ScriptedSource(() => ({ landmarks: [a.lm, b.lm], blendshapes: [a.bs, b.bs], matrices: [a.m, b.m] }));
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, input(0, 0), { landmarker: src });
    expect(r.faceCount).toBe(2);
    expect(r.faceIndex).toBe(1);
    expect(r.rig!.jawOpen).toBeCloseTo(0.8, 5);
    expect(r.faceBoxes).toHaveLength(2);
  });

  it('reports no face with an idle rig instead of failing', () => {
    const src = new ScriptedSource(() => ({ landmarks: [], blendshapes: [], matrices: [] }));
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, input(0, 0), { landmarker: src });
    expect(r.faceCount).toBe(0);
    expect(r.landmarks).toBeNull();
    expect(r.rig!.faceFound).toBe(false);
  });

  it('ignores a malformed face (short landmark array)', () => {
    const good = faceAt(0.5, 0.3);
    const src = new ScriptedSource(() => ({ landmarks: [new Float32Array(9), good.lm], blendshapes: [good.bs, good.bs], matrices: [good.m, good.m] }));
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, input(0, 0), { landmarker: src });
    expect(r.faceCount).toBe(1);
    expect(r.faceIndex).toBe(0);
    expect(r.landmarks).toBe(good.lm);
  });

  it('skips the rig in landmarks-only mode', () => {
    const f = faceAt(0.5, 0.3);
    const src = new ScriptedSource(() => ({ landmarks: [f.lm], blendshapes: [f.bs], matrices: [f.m] }));
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, { ...input(0, 0), mode: 'landmarksOnly' }, { landmarker: src });
    expect(r.rig).toBeNull();
    expect(r.timings.rigMs).toBeUndefined();
    expect(r.landmarks).not.toBeNull();
  });

  it('sets the rest pose from recent frames', () => {
    const f = faceAt(0.5, 0.3, 0.4);
    const src = new ScriptedSource(() => ({ landmarks: [f.lm], blendshapes: [f.bs], matrices: [f.m] }));
    let s = INITIAL_PIPELINE_STATE;
    for (let i = 0; i < 5; i++) [s] = processFrame(s, input(i, i * 33), { landmarker: src });
    s = setRestPose(s, 4 / 3);
    const [, r] = processFrame(s, input(6, 200), { landmarker: src });
    expect(r.rig!.jawOpen).toBeCloseTo(0, 5);
  });
});

describe('nextTimestamp', () => {
  it('passes increasing time through untouched', () => {
    expect(nextTimestamp({ ...INITIAL_PIPELINE_STATE, lastTimestampMs: 10 }, 20)).toEqual({ timestampMs: 20, offsetMs: 0 });
  });
});

describe('processFrame features', () => {
  // A real face (the fixture's astronaut), recorded once for the shared feature vectors.
  const rec = JSON.parse(
    fs.readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8'),
  ) as { image_width_px: number; image_height_px: number; landmarks_normalized: number[][]; blendshapes: number[] };
  const lm = Float32Array.from(rec.landmarks_normalized.flat());
  const bs = Float32Array.from(rec.blendshapes);
  const src: LandmarkSource = { detect: () => ({ landmarks: [lm], blendshapes: [bs], matrices: [composeFaceMatrix({ yawRad: 0, pitchRad: 0, rollRad: 0, translationCm: [0, 0, -50] })] }) };
  const img = { width: rec.image_width_px, height: rec.image_height_px } as ImageData;
  const frame = (features: 'off' | 'geometry' | 'all') => ({ ...input(0, 0), image: img, features });

  it('computes nothing when features are off (the default)', () => {
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, frame('off'), { landmarker: src });
    expect(r.features).toBeNull();
    expect(r.timings.featuresMs).toBeUndefined();
  });

  it('computes the geometric blocks and the blendshapes in geometry mode', () => {
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, frame('geometry'), { landmarker: src });
    expect(r.features?.ok).toBe(true);
    if (!r.features?.ok) return;
    expect(r.features.blocks.eq5).toHaveLength(10);
    expect(r.features.blocks.blendshapes).toHaveLength(52);
    expect(r.features.blocks.hog).toBeUndefined();
  });

  it('adds HoG and LBP from the crop in all mode, using the matrix from normalisation', () => {
    const matrices: number[][] = [];
    const makeCrop = (_i: unknown, m: Float64Array) => {
      matrices.push(Array.from(m));
      return new Uint8Array(100 * 100).fill(128);
    };
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, frame('all'), { landmarker: src, makeCrop });
    expect(matrices).toHaveLength(1);
    expect(r.features?.ok && r.features.blocks.hog && r.features.blocks.lbp).toBeTruthy();
  });

  it('reports why features failed instead of producing NaN', () => {
    const flat = new Float32Array(lm);
    // Collapse every point onto one: zero inter-ocular distance.
    for (let i = 0; i < flat.length; i += 3) {
      flat[i] = 0.5;
      flat[i + 1] = 0.5;
    }
    const degenerate: LandmarkSource = { detect: () => ({ landmarks: [flat], blendshapes: [bs], matrices: [] }) };
    const [, r] = processFrame(INITIAL_PIPELINE_STATE, frame('geometry'), { landmarker: degenerate });
    expect(r.features).toEqual({ ok: false, reason: 'degenerate_eyes' });
  });
});
