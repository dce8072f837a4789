// The face crop cut from a frame (canvas, VideoFrame): the window read from a VideoFrame, and the grey conversion.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { normalizeFace, type FaceFrame } from '../features';
import { cropWindow } from './crop';

const REC = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8')) as {
  image_width_px: number;
  image_height_px: number;
  landmarks_normalized: number[][];
};
const FRAME = normalizeFace(REC.landmarks_normalized.map(([x, y, z]) => ({ x, y, z })), REC.image_width_px, REC.image_height_px) as FaceFrame;

describe('cropWindow (crop.ts)', () => {
  const frame = (w: number, h: number, extra: object = {}) => ({
    displayWidth: w,
    displayHeight: h,
    visibleRect: { x: 0, y: 0, width: w, height: h } as DOMRectReadOnly,
    ...extra,
  });

  it('covers the preimage of the crop with a margin, even-aligned and inside the frame', () => {
    const win = cropWindow(frame(640, 480), FRAME.matrixPxToCrop)!;
    const m = FRAME.matrixPxToCrop;
    const det = m[0] * m[4] - m[1] * m[3];
    for (const [u, v] of [[0, 0], [100, 0], [0, 100], [100, 100]]) {
      const x = (m[4] * (u - m[2]) - m[1] * (v - m[5])) / det;
      const y = (-m[3] * (u - m[2]) + m[0] * (v - m[5])) / det;
      expect(x).toBeGreaterThanOrEqual(Math.max(0, win.x + 2));
      expect(y).toBeGreaterThanOrEqual(Math.max(0, win.y + 2));
      expect(x).toBeLessThanOrEqual(Math.min(640, win.x + win.width - 2));
      expect(y).toBeLessThanOrEqual(Math.min(480, win.y + win.height - 2));
    }
    for (const v of [win.x, win.y, win.width, win.height]) expect(v % 2).toBe(0);
  });

  it('falls back to the whole frame for rotated, flipped or offset frames and off-frame crops', () => {
    const m = FRAME.matrixPxToCrop;
    expect(cropWindow(frame(640, 480, { rotation: 90 }), m)).toBeNull();
    expect(cropWindow(frame(640, 480, { flip: true }), m)).toBeNull();
    expect(cropWindow({ ...frame(640, 480), visibleRect: { x: 8, y: 0, width: 632, height: 480 } as DOMRectReadOnly }, m)).toBeNull();
    expect(cropWindow(frame(640, 480), Float64Array.of(1, 0, 5000, 0, 1, 0))).toBeNull();
  });
});

describe('rgbaToGrey (crop.ts)', () => {
  it('uses round(0.299 R + 0.587 G + 0.114 B), as the Python crop does', async () => {
    // crop.ts touches OffscreenCanvas only inside makeCrop, so importing it in Node is safe.
    const { rgbaToGrey } = await import('./crop');
    expect([...rgbaToGrey([255, 255, 255, 255, 255, 0, 0, 255, 0, 255, 0, 0, 10, 20, 30, 255])]).toEqual([255, 76, 150, 18]);
  });
});
