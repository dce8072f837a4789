import { describe, expect, it } from 'vitest';
import { landmarkBox, selectFace, type Box } from './faceSelection';

const small: Box = [0.05, 0.4, 0.2, 0.6]; // image-left, small
const big: Box = [0.6, 0.2, 0.95, 0.8]; // image-right, big
const mid: Box = [0.42, 0.4, 0.58, 0.6]; // centre

describe('selectFace', () => {
  it.each([
    ['largest', [small, big, mid], 1],
    ['central', [small, big, mid], 2],
    // Mirrored preview: the image-right face appears on screen-left.
    ['screenLeft', [small, big, mid], 1],
    ['screenRight', [small, big, mid], 0],
  ] as const)('%s picks face %#', (rule, boxes, expected) => {
    expect(selectFace(boxes, rule, 4 / 3)).toBe(expected);
  });

  it('uses image sides when the preview is not mirrored', () => {
    expect(selectFace([small, big], 'screenLeft', 4 / 3, false)).toBe(0);
  });

  it('returns -1 with no faces', () => {
    expect(selectFace([], 'largest', 1)).toBe(-1);
  });
});

describe('landmarkBox', () => {
  it('bounds the points', () => {
    expect(landmarkBox([0.2, 0.3, 0, 0.4, 0.1, 0, 0.3, 0.5, 0])).toEqual([0.2, 0.1, 0.4, 0.5]);
  });
});
