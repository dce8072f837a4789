import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { parseCanonicalFaceMesh } from '../mesh/canonicalMesh';
import { STYLISED_LANDMARK_INDICES } from '../mesh/stylised/landmarks';
import { boxAsLandmarks, characterFaceBox, humanFrameMargins } from './faceBox';

const MESH = path.resolve(import.meta.dirname, '../../../../public/models/canonical_face_mesh.json');

describe('the character face box', () => {
  it('measures, on the canonical face, how far the face reaches past the landmark groups: a forehead above, a chin below, cheeks each side', () => {
    const mesh = parseCanonicalFaceMesh(JSON.parse(fs.readFileSync(MESH, 'utf8')));
    const m = humanFrameMargins(mesh.positionsCm);
    // The brows are well below the hairline and the lower lip above the chin.
    expect(m.top).toBeGreaterThan(0.3);
    expect(m.bottom).toBeGreaterThan(0.15);
    // Left and right alike on a symmetric face.
    expect(m.left).toBeGreaterThan(0.05);
    expect(Math.abs(m.left - m.right)).toBeLessThan(0.02);
  });

  it('widens the landmarks\' box by the margins, and hands it to cropPlacement as two corner landmarks', () => {
    const xy = new Float32Array(2 * STYLISED_LANDMARK_INDICES.length);
    STYLISED_LANDMARK_INDICES.forEach((_, k) => {
      xy[2 * k] = 100 + (k % 5) * 10; // x 100..140
      xy[2 * k + 1] = 50 + (k % 3) * 20; // y 50..90
    });
    const box = characterFaceBox(xy, { left: 0.1, right: 0.2, top: 0.5, bottom: 0.25 });
    expect(box).toEqual([96, 30, 148, 100]);
    expect(Array.from(boxAsLandmarks(box, 200, 100))).toEqual([0.48, 0.3, 0, 0.74, 1, 0].map((v) => Math.fround(v)));
  });

  it('refuses a mesh too small to hold the landmark groups', () => {
    expect(() => humanFrameMargins(new Float32Array(30))).toThrow(/10 vertices/);
  });
});
