import { describe, expect, it } from 'vitest';
import { cropPlacement, rgbaToNhwc } from './faceBox';
import { CANONICAL_LABELS, canonicalName, reorderIndex } from './labels';
import { initialCanonicalSmoother, smoothCanonical } from './smoothing';

describe('canonical labels', () => {
  it('maps dataset and network synonyms onto the seven', () => {
    expect(['happy', 'Angry', 'sad', 'surprised', 'fearful', 'disgusted', 'neutral'].map(canonicalName)).toEqual(['joy', 'anger', 'sadness', 'surprise', 'fear', 'disgust', 'neutral']);
    expect(canonicalName('contempt')).toBeNull();
  });
  it("reorders face-api's output into the app's order (neutral first)", () => {
    const faceapi = ['neutral', 'happy', 'sad', 'angry', 'fearful', 'disgusted', 'surprised'];
    const idx = reorderIndex(faceapi);
    expect(idx.map((i) => canonicalName(faceapi[i]))).toEqual([...CANONICAL_LABELS]);
    expect(() => reorderIndex(['neutral', 'happy'])).toThrow(/have no "anger"/);
  });
});

describe('cropPlacement (port of training/convert/crop.py)', () => {
  const box = (x0: number, y0: number, x1: number, y1: number, w: number, h: number) => [x0 / w, y0 / h, 0, x1 / w, y1 / h, 0, x0 / w, y1 / h, 0];
  it('pads a tall box to a centred square: round(diff/2) after, the rest before', () => {
    // 640x480 image, box 100..160 x 50..150: 60 wide, 100 tall → 40 px of padding, 20 before.
    const p = cropPlacement(box(100, 50, 160, 150, 640, 480), 640, 480, 112)!;
    expect([p.sx, p.sy, p.sw, p.sh]).toEqual([100, 50, 60, 100]);
    expect(p.dy).toBe(0);
    expect(p.dh).toBeCloseTo(112);
    expect(p.dx).toBeCloseTo((20 * 112) / 100);
    expect(p.dw).toBeCloseTo((60 * 112) / 100);
  });
  it('clips to the image and scales about the centre', () => {
    const p = cropPlacement(box(600, 400, 700, 500, 640, 480), 640, 480, 112, 1.07)!;
    expect(p.sx + p.sw).toBe(640);
    expect(p.sy + p.sh).toBe(480);
  });
  it('gives null for an empty or non-finite box', () => {
    expect(cropPlacement(box(10, 10, 10, 10, 640, 480), 640, 480, 112)).toBeNull();
    expect(cropPlacement([NaN, 0, 0], 640, 480, 112)).toBeNull();
  });
  it('rgbaToNhwc drops alpha and keeps raw 0..255 values', () => {
    expect(Array.from(rgbaToNhwc([1, 2, 3, 255, 4, 5, 6, 0], new Float32Array(6)))).toEqual([1, 2, 3, 4, 5, 6]);
  });
});

describe('canonical smoothing', () => {
  const joy = CANONICAL_LABELS.indexOf('joy');
  const frame = (pJoy: number) => Float32Array.from(CANONICAL_LABELS, (_, i) => (i === joy ? pJoy : i === 0 ? 1 - pJoy : 0) + 1e-4);
  it('a sustained expression is decided within a few frames; one-frame blips are not', () => {
    let s = initialCanonicalSmoother();
    let label = '';
    [s, { label }] = smoothCanonical(s, frame(0.95));
    expect(label).toBe('neutral');
    const labels: string[] = [];
    for (let i = 0; i < 5; i++) {
      [s, { label }] = smoothCanonical(s, frame(0.95));
      labels.push(label);
    }
    expect(labels.at(-1)).toBe('joy');
    // And back to neutral once the face relaxes.
    for (let i = 0; i < 10; i++) [s, { label }] = smoothCanonical(s, frame(0.02));
    expect(label).toBe('neutral');
  });
});
