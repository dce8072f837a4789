// Canonical-frame meshes → the stage's world space, and the measurements the semantic face reports.
import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { FACE_FIT } from './landmarkSpace';
import { canonicalToWorld, displayFit, faceMetrics, vertexHash } from './semanticFaceGeometry';

const MESH = path.resolve(import.meta.dirname, '../../../../public/models/canonical_face_mesh.json');

describe.skipIf(!fs.existsSync(MESH))('with the canonical mesh (skipped until `npm run setup`)', () => {
  const ref = Float32Array.from(JSON.parse(fs.readFileSync(MESH, 'utf8')).positionsCm as number[]);
  const fit = displayFit(ref);
  const world = canonicalToWorld(ref, fit, true, new Float32Array(ref.length));
  const p = (v: Float32Array, i: number) => [v[3 * i], v[3 * i + 1], v[3 * i + 2]];

  it('fits the reference to the stage\'s face height, centred', () => {
    const h = Math.hypot(...p(world, 10).map((x, k) => x - p(world, 152)[k]));
    expect(h).toBeCloseTo(FACE_FIT.faceHeight, 5);
    const mean = [0, 1, 2].map((k) => world.filter((_, i) => i % 3 === k).reduce((a, b) => a + b, 0) / 468);
    mean.forEach((m) => expect(Math.abs(m)).toBeLessThan(1e-5));
  });

  it('mirrors: the performer\'s left eye corner (263) shows on screen-left, as in a mirror', () => {
    expect(ref[3 * 263]).toBeGreaterThan(0);
    expect(p(world, 263)[0]).toBeLessThan(0);
    const unmirrored = canonicalToWorld(ref, fit, false, new Float32Array(ref.length));
    expect(p(unmirrored, 263)[0]).toBeGreaterThan(0);
    // Up stays up, the nose tip stays towards the viewer.
    expect(p(world, 10)[1]).toBeGreaterThan(p(world, 152)[1]);
    expect(p(world, 1)[2]).toBeGreaterThan(0);
  });

  it('keeps the reference\'s fit for a bigger face, so the size difference shows', () => {
    const big = ref.map((x) => x * 1.2);
    const out = canonicalToWorld(big, fit, true, new Float32Array(ref.length));
    const h = Math.hypot(...p(out, 10).map((x, k) => x - p(out, 152)[k]));
    expect(h).toBeCloseTo(FACE_FIT.faceHeight * 1.2, 4);
  });

  it('measures a closed mouth as a small lip gap and the bounding box in cm', () => {
    const m = faceMetrics(ref);
    expect(m.jawOpen).toBeLessThan(0.05);
    expect(m.widthCm).toBeGreaterThan(12);
    expect(m.heightCm).toBeGreaterThan(15);
    const open = ref.slice();
    open[3 * 14 + 1] -= 1.5; // lower inner lip 15 mm down
    expect(faceMetrics(open).lipGapMm - m.lipGapMm).toBeGreaterThan(10);
  });
});

describe('vertexHash', () => {
  it('is equal for equal meshes and changes when one vertex moves by 0.1 mm', () => {
    const a = Float32Array.from({ length: 1404 }, (_, i) => Math.sin(i));
    expect(vertexHash(a)).toBe(vertexHash(a.slice()));
    const b = a.slice();
    b[700] += 0.01;
    expect(vertexHash(b)).not.toBe(vertexHash(a));
    expect(vertexHash(a)).toMatch(/^[0-9a-f]{8}$/);
  });
});
