// Recorded face data → canonical-frame vertices (capture.ts), against the Python reference's
// vectors when they exist, and on its own on MediaPipe's output for one photo placed five ways.
import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { CaptureError, STABLE_VERTICES, canonicalSpaceVertices, meanVertices, similarityFit } from './capture';

const ROOT = path.resolve(import.meta.dirname, '../../..');
const MESH = path.join(ROOT, 'public/models/canonical_face_mesh.json');
const FRAMES = path.join(ROOT, 'tests/vectors/face_capture_frames.json');
const VECTORS = path.join(ROOT, 'tests/vectors/face_capture.v1.json');
const HINT = 'regenerate with `.venv/bin/python -m training.vae.vectors`';

interface RecordedFrame { name: string; image_width_px: number; image_height_px: number; landmarks_normalized: number[][]; matrix_column_major: number[] }

const canonical = fs.existsSync(MESH) ? Float64Array.from(JSON.parse(fs.readFileSync(MESH, 'utf8')).positionsCm as number[]) : null;
const frames: RecordedFrame[] = fs.existsSync(FRAMES) ? JSON.parse(fs.readFileSync(FRAMES, 'utf8')).frames : [];
const toFrame = (f: RecordedFrame) => ({ landmarks: f.landmarks_normalized.flat(), transformMatrix: f.matrix_column_major, widthPx: f.image_width_px, heightPx: f.image_height_px });

/** A rotation (row-major) from yaw, pitch, roll. */
function rotation(yaw: number, pitch: number, roll: number): number[] {
  const [cy, sy, cp, sp, cr, sr] = [Math.cos(yaw), Math.sin(yaw), Math.cos(pitch), Math.sin(pitch), Math.cos(roll), Math.sin(roll)];
  const ry = [cy, 0, sy, 0, 1, 0, -sy, 0, cy];
  const rx = [1, 0, 0, 0, cp, -sp, 0, sp, cp];
  const rz = [cr, -sr, 0, sr, cr, 0, 0, 0, 1];
  const mul = (a: number[], b: number[]) => Array.from({ length: 9 }, (_, i) => [0, 1, 2].reduce((s, k) => s + a[3 * Math.floor(i / 3) + k] * b[3 * k + (i % 3)], 0));
  return mul(mul(ry, rx), rz);
}

describe('similarityFit', () => {
  it('recovers a known scale, rotation and translation (no reflection)', () => {
    const pts = Array.from({ length: 30 }, (_, i) => [Math.sin(i * 1.3) * 5, Math.cos(i * 0.7) * 4, Math.sin(i * 2.1) * 3]).flat();
    const r = rotation(0.4, -0.3, 0.9);
    const target = new Float64Array(pts.length);
    for (let i = 0; i < pts.length / 3; i++) for (let a = 0; a < 3; a++) {
      target[3 * i + a] = 2.5 * (r[3 * a] * pts[3 * i] + r[3 * a + 1] * pts[3 * i + 1] + r[3 * a + 2] * pts[3 * i + 2]) + [1, -2, 3][a];
    }
    const fit = similarityFit(pts, target);
    expect(fit.s).toBeCloseTo(2.5, 9);
    for (let i = 0; i < 9; i++) expect(fit.r[i]).toBeCloseTo(r[i], 9);
    expect(Array.from(fit.t).map((x) => Number(x.toFixed(9)))).toEqual([1, -2, 3]);
  });

  it('never answers with a reflection, even for mirrored points', () => {
    const pts = Array.from({ length: 20 }, (_, i) => [Math.sin(i) * 3, Math.cos(i * 1.7) * 2, i * 0.1]).flat();
    const mirrored = pts.map((v, i) => (i % 3 === 0 ? -v : v));
    const { r } = similarityFit(pts, mirrored);
    const det = r[0] * (r[4] * r[8] - r[5] * r[7]) - r[1] * (r[3] * r[8] - r[5] * r[6]) + r[2] * (r[3] * r[7] - r[4] * r[6]);
    expect(det).toBeCloseTo(1, 9);
  });

  it('says when the points coincide', () => {
    expect(() => similarityFit([1, 1, 1, 1, 1, 1], [0, 0, 0, 1, 2, 3])).toThrow(/coincide/);
  });
});

describe.skipIf(!canonical)('canonicalSpaceVertices (skipped until `npm run setup` wrote the canonical mesh)', () => {
  const mesh = canonical!;

  it('puts the canonical mesh back exactly after any head pose, position and image size', () => {
    const n = 468;
    for (const [yaw, pitch, roll, w, h] of [[0, 0, 0, 640, 480], [0.5, -0.2, 0.3, 1280, 720], [-0.6, 0.3, -0.5, 480, 640]]) {
      const r = rotation(yaw, pitch, roll);
      const lm = new Float64Array(3 * n);
      for (let i = 0; i < n; i++) {
        const v = [0, 1, 2].map((a) => r[3 * a] * mesh[3 * i] + r[3 * a + 1] * mesh[3 * i + 1] + r[3 * a + 2] * mesh[3 * i + 2]);
        // Canonical axes → normalised image coordinates (x right, y down, z away), 8 px per cm.
        lm[3 * i] = (w / 2 + 8 * v[0]) / w;
        lm[3 * i + 1] = (h / 2 - 8 * v[1]) / h;
        lm[3 * i + 2] = (-8 * v[2]) / w;
      }
      const matrix = [r[0], r[3], r[6], 0, r[1], r[4], r[7], 0, r[2], r[5], r[8], 0, 0, 0, -40, 1];
      const res = canonicalSpaceVertices({ landmarks: lm, transformMatrix: matrix, widthPx: w, heightPx: h }, mesh);
      let worst = 0;
      for (let i = 0; i < 3 * n; i++) worst = Math.max(worst, Math.abs(res.vertices[i] - mesh[i]));
      expect(worst, `yaw ${yaw} pitch ${pitch} roll ${roll}`).toBeLessThan(1e-4);
      expect(res.scale).toBeCloseTo(1 / 8, 9);
      expect(res.stableRmsCm).toBeLessThan(1e-5);
      expect(res.matrixAngleDeg).toBeLessThan(1e-3);
      expect(res.usable).toBe(true);
    }
  });

  it.skipIf(frames.length === 0)('gives one face for one photo placed five ways (MediaPipe output)', () => {
    const results = frames.map((f) => canonicalSpaceVertices(toFrame(f), mesh));
    for (const [i, r] of results.entries()) {
      // A real face: its stable vertices 3-6 mm from the canonical mesh, pose within 7-9° of the matrix (Python: 0.41-0.44 cm, 6.6-9.0°).
      expect(r.usable, frames[i].name).toBe(true);
      expect(r.stableRmsCm).toBeGreaterThan(0.3);
      expect(r.stableRmsCm).toBeLessThan(0.6);
      expect(r.matrixAngleDeg).toBeGreaterThan(5);
      expect(r.matrixAngleDeg).toBeLessThan(10);
    }
    const mean = meanVertices(results.map((r) => r.vertices));
    for (const r of results) {
      let sum = 0;
      for (let i = 0; i < 468; i++) sum += Math.hypot(r.vertices[3 * i] - mean[3 * i], r.vertices[3 * i + 1] - mean[3 * i + 1], r.vertices[3 * i + 2] - mean[3 * i + 2]);
      expect((10 * sum) / 468, 'mean distance to the five placements\' mean, mm').toBeLessThan(3);
    }
  });

  it('names what is wrong with a bad frame', () => {
    const ok = { landmarks: new Float64Array(478 * 3).fill(0.5), transformMatrix: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, -40, 1], widthPx: 640, heightPx: 480 };
    expect(() => canonicalSpaceVertices({ ...ok, landmarks: new Float64Array(30) }, mesh)).toThrow(/468 landmarks/);
    expect(() => canonicalSpaceVertices({ ...ok, transformMatrix: [1, 2] }, mesh)).toThrow(/4 x 4/);
    expect(() => canonicalSpaceVertices({ ...ok, widthPx: 0 }, mesh)).toThrow(/frame size/);
    expect(() => canonicalSpaceVertices({ ...ok, transformMatrix: new Array(16).fill(0) }, mesh)).toThrow(/no usable rotation/);
    expect(() => canonicalSpaceVertices(ok, mesh)).toThrow(CaptureError);
    const nan = Float64Array.from(ok.landmarks);
    nan[STABLE_VERTICES[0] * 3] = NaN;
    expect(() => canonicalSpaceVertices({ ...ok, landmarks: nan }, mesh)).toThrow(/finite/);
  });
});

// The reference's own numbers (training/vae/vectors.py): every case, errors included.
describe.skipIf(!fs.existsSync(VECTORS) || !canonical)('face_capture.v1.json (Python reference)', () => {
  const doc = fs.existsSync(VECTORS) ? JSON.parse(fs.readFileSync(VECTORS, 'utf8')) : { cases: [], tolerance: {} };
  // null in an input stands for NaN (JSON has none).
  const nums = (a: (number | null)[]) => a.map((x) => (x === null ? NaN : x));
  it.each(((doc.cases ?? []) as Record<string, unknown>[]).map((c) => [String(c.name), c] as const))('%s matches Python', (_n, c) => {
    const input = c.input as { landmarks_normalized: (number | null)[]; image_width_px: number; image_height_px: number; matrix_column_major: (number | null)[] };
    const frame = { landmarks: nums(input.landmarks_normalized), transformMatrix: nums(input.matrix_column_major), widthPx: input.image_width_px, heightPx: input.image_height_px };
    if (c.expected_error) {
      expect(() => canonicalSpaceVertices(frame, canonical!)).toThrow(CaptureError);
      expect(() => canonicalSpaceVertices(frame, canonical!)).toThrow(String(c.expected_error));
      return;
    }
    const want = c.expected as { vertices: number[]; scale: number; rotation_row_major: number[]; translation_cm: number[]; stable_rms_cm: number; matrix_angle_deg: number; usable: boolean };
    const res = canonicalSpaceVertices(frame, canonical!);
    const { abs, rel } = doc.tolerance as { abs: number; rel: number };
    const close = (got: number, exp: number) => Math.abs(got - exp) <= abs + rel * Math.abs(exp);
    const bad = want.vertices.map((x, i) => [i, res.vertices[i], x] as const).filter(([, g, x]) => !close(g, x));
    expect(bad.slice(0, 3), `${bad.length} vertex values differ; ${HINT}`).toEqual([]);
    expect(close(res.scale, want.scale), `scale ${res.scale} vs ${want.scale}`).toBe(true);
    want.rotation_row_major.forEach((x, i) => expect(close(res.rotation[i], x), `R[${i}]`).toBe(true));
    want.translation_cm.forEach((x, i) => expect(close(res.translation[i], x), `t[${i}]`).toBe(true));
    expect(close(res.stableRmsCm, want.stable_rms_cm)).toBe(true);
    // acos is steep near 0°: compare the angle a little more loosely than the coordinates.
    expect(Math.abs(res.matrixAngleDeg - want.matrix_angle_deg)).toBeLessThan(1e-3);
    expect(res.usable).toBe(want.usable);
  });
});
