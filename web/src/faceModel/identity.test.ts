// Identity codes and the identity panel's logic (identity.ts, controls.ts): seeded samples of the
// prior, interpolation, exaggeration, recorded faces, and the store the panel and character share.
import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { ControlsStore, INITIAL_CONTROLS, SAMPLE_COUNT, effectiveIdentity, identityCode, identityOptions } from './controls';
import { EXAGGERATION_RANGE, blendIdentity, sampleIdentityCode, sampleIdentities } from './identity';
import { GUIDED_STEPS, MAX_STEP_STRETCH, StepCollector, stepDone } from './recording';
import { vertexDistances, sweepValue, weightsWith, mouthWidthCm } from './compare';

describe('sampleIdentityCode', () => {
  it('is the same code for the same seed on every run, another for another seed', () => {
    expect(Array.from(sampleIdentityCode(32, 3))).toEqual(Array.from(sampleIdentityCode(32, 3)));
    expect(Array.from(sampleIdentityCode(32, 3))).not.toEqual(Array.from(sampleIdentityCode(32, 4)));
  });

  it('draws from N(0, 1): mean ≈ 0, variance ≈ 1 over many draws', () => {
    const z = sampleIdentityCode(20000, 11);
    const mean = z.reduce((a, b) => a + b, 0) / z.length;
    const variance = z.reduce((a, b) => a + (b - mean) ** 2, 0) / z.length;
    expect(Math.abs(mean)).toBeLessThan(0.03);
    expect(Math.abs(variance - 1)).toBeLessThan(0.05);
  });

  it('fills odd lengths', () => {
    expect(sampleIdentityCode(7, 1).every(Number.isFinite)).toBe(true);
  });

  it('labels the fixed samples 1..n', () => {
    expect(sampleIdentities(8, 3).map((s) => s.label)).toEqual(['Sample 1', 'Sample 2', 'Sample 3']);
  });
});

describe('blendIdentity', () => {
  const a = Float32Array.of(1, 2, 3);
  const b = Float32Array.of(-1, 0, 5);

  it('goes from A (t = 0) to B (t = 1) in a straight line', () => {
    expect(Array.from(blendIdentity(a, b, 0, 1))).toEqual([1, 2, 3]);
    expect(Array.from(blendIdentity(a, b, 1, 1))).toEqual([-1, 0, 5]);
    expect(Array.from(blendIdentity(a, b, 0.5, 1))).toEqual([0, 1, 4]);
  });

  it('scales away from the mean face: 0 is the mean, 2 twice as far', () => {
    expect(Array.from(blendIdentity(a, null, 0, 0))).toEqual([0, 0, 0]);
    expect(Array.from(blendIdentity(a, null, 0.7, 2))).toEqual([2, 4, 6]);
  });

  it('clamps to the sliders and treats NaN as the default', () => {
    expect(Array.from(blendIdentity(a, b, 7, 99))).toEqual(Array.from(blendIdentity(a, b, 1, EXAGGERATION_RANGE.max)));
    expect(Array.from(blendIdentity(a, b, NaN, NaN))).toEqual([1, 2, 3]);
  });
});

describe('semantic face controls', () => {
  it('resolves samples, recorded faces and unknown keys', () => {
    const rec = { key: 'face:4', label: 'Ann (session 4)', zId: Float32Array.of(1, 1, 1, 1) };
    const c = { ...INITIAL_CONTROLS, recorded: [rec] };
    expect(Array.from(identityCode(c, 'sample:2', 4)!)).toEqual(Array.from(sampleIdentityCode(4, 2)));
    expect(identityCode(c, 'face:4', 4)).toBe(rec.zId);
    expect(identityCode(c, 'face:4', 8), 'a code of another model size is not used').toBeNull();
    expect(identityCode(c, 'face:9', 4)).toBeNull();
    expect(Array.from(identityCode(c, 'mean', 3)!)).toEqual([0, 0, 0]);
  });

  it('shows the blended, exaggerated code; an unknown A falls back to the mean face', () => {
    const c = { ...INITIAL_CONTROLS, identityA: 'sample:1', identityB: 'sample:2', blend: 0.25, exaggeration: 2 };
    const want = blendIdentity(sampleIdentityCode(6, 1), sampleIdentityCode(6, 2), 0.25, 2);
    expect(Array.from(effectiveIdentity(c, 6))).toEqual(Array.from(want));
    expect(Array.from(effectiveIdentity({ ...INITIAL_CONTROLS, identityA: 'face:1' }, 3))).toEqual([0, 0, 0]);
  });

  it('offers the mean face, the fixed samples, then random ones, then recorded faces', () => {
    const c = { ...INITIAL_CONTROLS, randomSeeds: [1001], recorded: [{ key: 'face:2', label: 'Me', zId: new Float32Array(1) }] };
    const o = identityOptions(c);
    expect(o).toHaveLength(SAMPLE_COUNT + 3);
    expect(o[0]).toEqual({ key: 'mean', label: 'Mean face' });
    expect(o[1]).toEqual({ key: 'sample:1', label: 'Sample 1' });
    expect(o[SAMPLE_COUNT + 1]).toEqual({ key: 'sample:1001', label: 'Random 1' });
    expect(o[SAMPLE_COUNT + 2]).toEqual({ key: 'face:2', label: 'Me' });
  });

  it('tells every subscriber about every change until it unsubscribes', () => {
    const store = new ControlsStore();
    const seen: number[] = [];
    const stop = store.subscribe((c) => seen.push(c.exaggeration));
    store.update({ exaggeration: 2 });
    store.update((c) => ({ exaggeration: c.exaggeration + 0.5 }));
    stop();
    store.update({ exaggeration: 0 });
    expect(seen).toEqual([1, 2, 2.5]);
  });
});

describe('guided recording', () => {
  it('records neutral first, then eight expressions of ~2 s', () => {
    expect(GUIDED_STEPS[0]).toMatchObject({ expression: 'neutral', seconds: 3 });
    expect(GUIDED_STEPS.map((s) => s.expression)).toEqual(['neutral', 'jaw open', 'smile', 'pucker', 'brows up', 'frown', 'mouth left', 'mouth right', 'eyes closed']);
    // Names the server accepts: letters, digits, spaces, '_', '-', '.'.
    for (const s of GUIDED_STEPS) expect(s.expression).toMatch(/^[A-Za-z0-9][A-Za-z0-9 _.-]{0,63}$/);
  });

  it('holds a step past its seconds until it has its frames, up to MAX_STEP_STRETCH × as long', () => {
    const step = GUIDED_STEPS[1]; // 2 s, 5 frames
    expect(stepDone(step, 1900, 60)).toBe(false); // never before its time
    expect(stepDone(step, 2000, step.minFrames)).toBe(true);
    expect(stepDone(step, 2000, step.minFrames - 1)).toBe(false); // a slow machine: hold on
    expect(stepDone(step, MAX_STEP_STRETCH * 2000 - 1, 0)).toBe(false);
    expect(stepDone(step, MAX_STEP_STRETCH * 2000, 0)).toBe(true); // no face at all: give up with what there is
  });

  it('leaves out frames without a face or matrix and says why', () => {
    const c = new StepCollector(new Float64Array(1404));
    c.add({ landmarks: null, blendshapes: null, transformMatrix: null, sourceWidthPx: 640, sourceHeightPx: 480 });
    c.add({ landmarks: new Float32Array(1434), blendshapes: new Float32Array(52), transformMatrix: null, sourceWidthPx: 640, sourceHeightPx: 480 });
    c.add({ landmarks: new Float32Array(1434).fill(0.5), blendshapes: new Float32Array(52), transformMatrix: Float32Array.of(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -40, 1), sourceWidthPx: 640, sourceHeightPx: 480 });
    expect(c.frames).toHaveLength(0);
    expect(c.noFace).toBe(1);
    expect(c.rejected).toBe(2);
    expect(c.summary()).toMatch(/0 frames, 1 without a face, 2 left out \(the stable landmarks coincide/);
  });
});

const ROOT = path.resolve(import.meta.dirname, '../../..');
const MESH = path.join(ROOT, 'public/models/canonical_face_mesh.json');
const FRAMES = path.join(ROOT, 'tests/vectors/face_capture_frames.json');

describe.skipIf(!fs.existsSync(MESH) || !fs.existsSync(FRAMES))('guided recording on MediaPipe frames', () => {
  it('turns each tracked frame into one upload row: 1404 canonical vertices + 52 blendshapes', () => {
    const canonical = Float64Array.from(JSON.parse(fs.readFileSync(MESH, 'utf8')).positionsCm as number[]);
    const frames = JSON.parse(fs.readFileSync(FRAMES, 'utf8')).frames as { image_width_px: number; image_height_px: number; landmarks_normalized: number[][]; matrix_column_major: number[]; blendshapes: number[] }[];
    const c = new StepCollector(canonical);
    for (const f of frames) {
      c.add({ landmarks: Float32Array.from(f.landmarks_normalized.flat()), blendshapes: Float32Array.from(f.blendshapes), transformMatrix: Float32Array.from(f.matrix_column_major), sourceWidthPx: f.image_width_px, sourceHeightPx: f.image_height_px });
    }
    expect(c.summary()).toBe(`${frames.length} frames`);
    for (const row of c.frames) {
      expect(row.vertices).toHaveLength(1404);
      expect(row.blendshapes).toHaveLength(52);
      expect(row.vertices.every(Number.isFinite)).toBe(true);
    }
    // Canonical frame: the nose tip sits in front (z) of the eye corners, as on the canonical mesh.
    const v = c.frames[0].vertices;
    expect(v[3 * 1 + 2]).toBeGreaterThan(v[3 * 33 + 2]);
  });
});

describe('demo numbers', () => {
  it('measures per-vertex distance in mm', () => {
    const d = vertexDistances(Float32Array.of(0, 0, 0, 1, 1, 1), Float32Array.of(0, 0, 0.3, 1, 1, 1));
    expect(d.meanMm).toBeCloseTo(1.5, 5);
    expect(d.maxMm).toBeCloseTo(3, 5);
    expect(() => vertexDistances(new Float32Array(3), new Float32Array(6))).toThrow(/differ in size/);
  });

  it('sweeps −2.5 → 2.5 → −2.5 over a period', () => {
    expect(sweepValue(0, 1000)).toBe(-2.5);
    expect(sweepValue(500, 1000)).toBe(2.5);
    expect(sweepValue(250, 1000)).toBeCloseTo(0, 9);
    expect(sweepValue(1000, 1000)).toBe(-2.5);
  });

  it('builds weights by name and refuses unknown names', () => {
    const names = ['_neutral', 'mouthLeft', 'mouthRight', ...Array.from({ length: 49 }, (_, i) => `x${i}`)];
    expect(Array.from(weightsWith(names, { mouthLeft: 1, mouthRight: 0.5 }).slice(0, 3))).toEqual([0, 1, 0.5]);
    expect(() => weightsWith(names, { nope: 1 })).toThrow(/unknown blendweight "nope"/);
  });

  it('measures the mouth between its corners', () => {
    const v = new Float32Array(1404);
    v[3 * 291] = 5;
    expect(mouthWidthCm(v)).toBe(5);
  });
});
