import { describe, expect, it } from 'vitest';
import { projectToImage, uniqueEdges } from './overlay';

describe('uniqueEdges', () => {
  it('lists a shared edge once', () => {
    // Two triangles sharing edge 1–2: 5 distinct edges.
    const e = uniqueEdges([0, 1, 2, 2, 1, 3]);
    expect(e.length / 2).toBe(5);
  });
});

describe('projectToImage', () => {
  it('puts a point on the optical axis at the image centre and +y above it', () => {
    expect(projectToImage(0, 0, -50, 4 / 3)).toEqual([0.5, 0.5]);
    const [, v] = projectToImage(0, 5, -50, 4 / 3);
    expect(v).toBeLessThan(0.5);
  });
});
