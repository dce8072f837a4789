import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseCanonicalFaceMesh } from './canonicalMesh';
import {
  FACE_FIT,
  computeSmoothNormals,
  createFaceMeasure,
  landmarksToWorld,
  mirroredTriangles,
  restMeshToWorld,
} from './landmarkSpace';

const N = 468;

/** 478 landmarks all at the frame centre except the ones given ([x, y, z] normalised, y down). */
function landmarks(points: Record<number, [number, number, number]>): Float32Array {
  const lm = new Float32Array(478 * 3);
  for (let i = 0; i < 478; i++) {
    const p = points[i] ?? [0.5, 0.5, 0];
    lm.set(p, 3 * i);
  }
  return lm;
}

function vec(a: Float32Array, i: number): [number, number, number] {
  return [a[3 * i], a[3 * i + 1], a[3 * i + 2]];
}

function dist(a: Float32Array, i: number, j: number): number {
  const [x, y, z] = vec(a, i);
  const [u, v, w] = vec(a, j);
  return Math.hypot(x - u, y - v, z - w);
}

/** A face of nominal size: forehead 10 and chin 152 0.45 frame heights apart. */
const nominal = { 10: [0.5, 0.275, 0], 152: [0.5, 0.725, 0] } as Record<number, [number, number, number]>;

describe('landmarksToWorld', () => {
  it('turns y-down screen coordinates into y-up world and fits a nominal face to the target height', () => {
    const out = new Float32Array(N * 3);
    const m = landmarksToWorld(landmarks(nominal), 4 / 3, out, createFaceMeasure());
    expect(vec(out, 10)[1]).toBeGreaterThan(vec(out, 152)[1]);
    expect(dist(out, 10, 152)).toBeCloseTo(FACE_FIT.faceHeight, 5);
    expect(m.faceHeight).toBeCloseTo(0.45, 5);
  });

  it('keeps screen x direction (landmarks are already mirrored) and scales x by the source aspect', () => {
    const out = new Float32Array(N * 3);
    const m = landmarksToWorld(landmarks({ ...nominal, 33: [0.6, 0.5, 0], 263: [0.4, 0.5, 0] }), 2, out, createFaceMeasure());
    expect(vec(out, 33)[0]).toBeGreaterThan(vec(out, 263)[0]);
    // 0.2 frame widths at aspect 2 = 0.4 frame heights, times the fit scale.
    expect(vec(out, 33)[0] - vec(out, 263)[0]).toBeCloseTo(0.4 * m.scale, 5);
  });

  it('puts landmarks closer to the camera (more negative z) nearer the viewer (+z)', () => {
    const out = new Float32Array(N * 3);
    landmarksToWorld(landmarks({ ...nominal, 1: [0.5, 0.5, -0.05], 234: [0.5, 0.5, 0.03] }), 4 / 3, out, createFaceMeasure());
    expect(vec(out, 1)[2]).toBeGreaterThan(vec(out, 234)[2]);
  });

  it('measures the inner-lip gap relative to face height', () => {
    const out = new Float32Array(N * 3);
    const m = landmarksToWorld(landmarks({ ...nominal, 13: [0.5, 0.6, 0], 14: [0.5, 0.645, 0] }), 4 / 3, out, createFaceMeasure());
    expect(m.mouthOpenRatio).toBeCloseTo(0.1, 4);
  });

  it('keeps a damped, clamped share of head position and size', () => {
    const shift = (dx: number) =>
      Object.fromEntries(Array.from({ length: 478 }, (_, i) => [i, [0.5 + dx, i === 10 ? 0.275 : i === 152 ? 0.725 : 0.5, 0]])) as Record<
        number,
        [number, number, number]
      >;
    const a = landmarksToWorld(landmarks(shift(0.1)), 1, new Float32Array(N * 3), createFaceMeasure());
    expect(a.offsetX).toBeCloseTo(0.1 * FACE_FIT.offsetGain, 5);
    // At aspect 2 the head sits 0.9 frame heights right of centre: far past the limit.
    const b = landmarksToWorld(landmarks(shift(0.45)), 2, new Float32Array(N * 3), createFaceMeasure());
    expect(b.offsetX).toBe(FACE_FIT.maxOffset);

    const big = new Float32Array(N * 3);
    landmarksToWorld(landmarks({ 10: [0.5, 0.05, 0], 152: [0.5, 0.95, 0] }), 1, big, createFaceMeasure());
    expect(dist(big, 10, 152)).toBeCloseTo(FACE_FIT.faceHeight * Math.pow(2, FACE_FIT.sizeExponent), 4);
    const tiny = new Float32Array(N * 3);
    landmarksToWorld(landmarks({ 10: [0.5, 0.48, 0], 152: [0.5, 0.52, 0] }), 1, tiny, createFaceMeasure());
    expect(dist(tiny, 10, 152)).toBeCloseTo(FACE_FIT.faceHeight * FACE_FIT.minSizeFactor, 4);
  });

  it('survives a broken aspect ratio with finite output', () => {
    const out = new Float32Array(N * 3);
    landmarksToWorld(landmarks(nominal), Number.NaN, out, createFaceMeasure());
    expect(out.every(Number.isFinite)).toBe(true);
  });
});

describe('computeSmoothNormals / mirroredTriangles', () => {
  const quad = [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 5, 5, 5];
  it('gives counter-clockwise faces +z normals and unused vertices a unit default', () => {
    const normals = new Float32Array(15);
    computeSmoothNormals(quad, [0, 1, 2, 0, 2, 3], normals);
    for (let i = 0; i < 4; i++) expect(Array.from(normals.slice(3 * i, 3 * i + 3))).toEqual([0, 0, 1]);
    expect(Array.from(normals.slice(12))).toEqual([0, 0, 1]);
  });

  it('reverses winding, which flips the normals', () => {
    const tris = mirroredTriangles([0, 1, 2, 0, 2, 3]);
    expect(Array.from(tris)).toEqual([0, 2, 1, 0, 3, 2]);
    const normals = new Float32Array(15);
    computeSmoothNormals(quad, tris, normals);
    expect(normals[2]).toBe(-1);
  });
});

const realFile = path.resolve(__dirname, '../../../../public/models/canonical_face_mesh.json');
describe.skipIf(!fs.existsSync(realFile))('with the real canonical mesh (skipped until `npm run setup`)', () => {
  const mesh = parseCanonicalFaceMesh(fs.existsSync(realFile) ? JSON.parse(fs.readFileSync(realFile, 'utf8')) : null);
  const tris = mirroredTriangles(mesh.triangles);

  it('shows the rest mesh mirrored, upright, at the target height, with outward normals', () => {
    const out = new Float32Array(N * 3);
    const m = restMeshToWorld(mesh, out, createFaceMeasure());
    // Landmark 33 is the subject's right eye corner: the mirror shows it on screen-right.
    expect(vec(out, 33)[0]).toBeGreaterThan(0);
    expect(vec(out, 10)[1]).toBeGreaterThan(vec(out, 152)[1]);
    expect(dist(out, 10, 152)).toBeCloseTo(FACE_FIT.faceHeight, 4);
    expect(m.mouthOpenRatio).toBeGreaterThan(0.01);
    expect(m.mouthOpenRatio).toBeLessThan(0.06);
    const normals = new Float32Array(N * 3);
    computeSmoothNormals(out, tris, normals);
    expect(normals[3 * 1 + 2]).toBeGreaterThan(0.8); // nose tip faces the viewer
  });

  it('gives live landmarks of the same face the same orientation as the rest mesh', () => {
    // Project the canonical face the way the tracker would see it in a mirrored 4:3 frame.
    const aspect = 4 / 3;
    const p = mesh.positionsCm;
    const k = FACE_FIT.nominalFrameHeight / Math.hypot(p[30] - p[456], p[31] - p[457], p[32] - p[458]); // 10 → 152
    const lm = new Float32Array(478 * 3);
    for (let i = 0; i < N; i++) {
      const [x, y, z] = [mesh.positionsCm[3 * i], mesh.positionsCm[3 * i + 1], mesh.positionsCm[3 * i + 2]];
      lm.set([0.5 - (x * k) / aspect, 0.5 - y * k, (-z * k) / aspect], 3 * i);
    }
    const live = new Float32Array(N * 3);
    const m = landmarksToWorld(lm, aspect, live, createFaceMeasure());
    const rest = new Float32Array(N * 3);
    restMeshToWorld(mesh, rest, createFaceMeasure());
    // Same shape up to the kept share of head position (the canonical origin is not the face centroid).
    for (let i = 0; i < N; i++) {
      expect(live[3 * i] - m.offsetX).toBeCloseTo(rest[3 * i], 3);
      expect(live[3 * i + 1] - m.offsetY).toBeCloseTo(rest[3 * i + 1], 3);
      expect(live[3 * i + 2]).toBeCloseTo(rest[3 * i + 2], 3);
    }
    const normals = new Float32Array(N * 3);
    computeSmoothNormals(live, tris, normals);
    expect(normals[3 * 1 + 2]).toBeGreaterThan(0.8);
  });
});
