import { describe, expect, it } from 'vitest';
import { cropPlacement, ferPlacement } from './faceBox';
import { faceExpressionInfo, ferInfo, inputTensorData, userModelInfo, type UserCanonicalModel } from './modelInfo';
import { CANONICAL_LABELS, canonicalName, reorderIndex } from '../classify/canonicalLabels';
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
  it("fer's box: 1.08 x the landmark width, centred 0.405 of the height down, square", () => {
    // Box 100..200 x 50..170 (100 wide, 120 tall): side 108, centre (150, 98.6) → 96..204 x 45..153.
    const p = ferPlacement(box(100, 50, 200, 170, 640, 480), 640, 480, 64)!;
    expect([p.sx, p.sy, p.sw, p.sh]).toEqual([96, 45, 108, 108]);
    expect([p.dx, p.dy, p.dw, p.dh]).toEqual([0, 0, 64, 64]);
    // Leaving the image at the top: the part above stays black (dy > 0).
    const q = ferPlacement(box(100, 0, 200, 60, 640, 480), 640, 480, 64)!;
    expect(q.sy).toBe(0);
    expect(q.dy).toBeGreaterThan(0);
  });
});

describe('network inputs', () => {
  const rgba = Uint8ClampedArray.from([10, 20, 30, 255, 200, 100, 50, 0, 0, 0, 0, 255, 255, 255, 255, 255]);
  it('face-api: NHWC RGB 0..255, alpha dropped', () => {
    const { data, dims } = inputTensorData({ ...faceExpressionInfo('/m'), size: 2 }, { data: rgba, size: 2, channels: 4 });
    expect(dims).toEqual([1, 2, 2, 3]);
    expect(Array.from(data)).toEqual([10, 20, 30, 200, 100, 50, 0, 0, 0, 255, 255, 255]);
  });
  it("fer: NHWC grey 0..255 with OpenCV's RGB2GRAY rounding", () => {
    const { data, dims } = inputTensorData({ ...ferInfo('/m'), size: 2 }, { data: rgba, size: 2, channels: 4 });
    expect(dims).toEqual([1, 2, 2, 1]);
    // 0.299*10 + 0.587*20 + 0.114*30 = 18.1 → 18; 0.299*200 + 0.587*100 + 0.114*50 = 124.2 → 124.
    expect(Array.from(data)).toEqual([18, 124, 0, 255]);
  });
  it('a crop of the wrong size is refused with the sizes in the message', () => {
    expect(() => inputTensorData(ferInfo('/m'), { data: rgba, size: 2, channels: 4 })).toThrow(/2px.*takes 64px/);
  });
});

describe('user-trained models (GET /api/canonical-models)', () => {
  const listed: UserCanonicalModel = {
    id: 'mine', name: 'My CNN', labels: ['anger', 'disgust', 'fear', 'joy', 'neutral', 'sadness', 'surprise'], url: '/api/canonical-models/mine/model',
    input: { name: 'image', shape: ['batch', 1, 100, 100], layout: 'NCHW', crop: 'aligned' }, outputName: 'probabilities',
  };
  it('an exported training.cnn model reads the aligned grey crop / 255', () => {
    const info = userModelInfo(listed);
    if ('error' in info) throw new Error(info.error);
    expect([info.crop, info.input, info.size, info.featuresName]).toEqual(['aligned', 'nchw-grey-unit', 100, null]);
    const { data, dims } = inputTensorData({ ...info, size: 1 }, { data: Uint8Array.from([51]), size: 1, channels: 1 });
    expect(dims).toEqual([1, 1, 1, 1]);
    expect(data[0]).toBeCloseTo(0.2);
  });
  it('says what is wrong with a model the app cannot feed', () => {
    expect(userModelInfo({ ...listed, labels: ['joy', 'neutral'] })).toEqual({ error: expect.stringMatching(/My CNN.*no "anger"/) });
    expect(userModelInfo({ ...listed, input: { ...listed.input, shape: ['batch', 3, 100, 100] } })).toEqual({ error: expect.stringMatching(/\[batch, 1, S, S\]/) });
    expect(userModelInfo({ ...listed, input: { ...listed.input, shape: ['batch', 1, 64, 64] } })).toEqual({ error: expect.stringMatching(/64 px/) });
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
