// Unit tests of the pure feature code: invariance sweeps, degenerate input, known HoG/LBP patterns, schema.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { seededUniform } from '../geometry/seededRandom';
import {
  applyRegionSelection,
  BLOCK_NAMES,
  blockSize,
  concatBlocks,
  D_BAR_PX,
  EYES_MID_CROP_PX,
  extractFeatures,
  FEATURE_BLOCKS,
  geometricEq5,
  hogCellHistograms,
  hogFeatures,
  HOG_BINS,
  HOG_REGION_OFFSETS,
  HOG_SIZE,
  LBP_BINS,
  LBP_UNIFORM_LABEL,
  lbpFeatures,
  LEFT_EYE_CONTOUR,
  meshFeatures,
  normalizeFace,
  REGIONS,
  RIGHT_EYE_CONTOUR,
  type FaceFrame,
  type NormalizedPoint,
} from './index';

const REC = JSON.parse(
  readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8'),
) as { image_width_px: number; image_height_px: number; landmarks_normalized: number[][]; blendshapes: number[]; crop_grey_b64: string };
const W = REC.image_width_px;
const H = REC.image_height_px;
const FACE: NormalizedPoint[] = REC.landmarks_normalized.map(([x, y, z]) => ({ x, y, z }));
const CROP = new Uint8Array(Buffer.from(REC.crop_grey_b64, 'base64'));

const rng = seededUniform;

function frameOf(points: readonly NormalizedPoint[] | null, w = W, h = H): FaceFrame {
  const f = normalizeFace(points, w, h);
  if (!f.ok) throw new Error(f.reason);
  return f;
}

function geo(points: readonly NormalizedPoint[], w = W, h = H): number[] {
  const f = frameOf(points, w, h);
  return [...geometricEq5(f.landmarksCropPx), ...meshFeatures(f.landmarksCropPx)];
}

/** The same face rotated/scaled about its centre and shifted, in a new image size (as in Python). */
function similarityCopy(angle: number, scale: number, sx: number, sy: number, nw: number, nh: number): NormalizedPoint[] {
  const px = FACE.map((p) => [p.x * W, p.y * H, p.z * W]);
  const cx = px.reduce((s, p) => s + p[0], 0) / px.length;
  const cy = px.reduce((s, p) => s + p[1], 0) / px.length;
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  return px.map(([x, y, z]) => {
    const dx = x - cx;
    const dy = y - cy;
    return { x: ((dx * c - dy * s) * scale + cx + sx) / nw, y: ((dx * s + dy * c) * scale + cy + sy) / nh, z: (z * scale) / nw };
  });
}

describe('normalizeFace', () => {
  it('puts the eye centres on the fixed row at the fixed distance', () => {
    const p = frameOf(FACE).landmarksCropPx;
    const mean = (idx: readonly number[], k: number) => idx.reduce((s, i) => s + p[3 * i + k], 0) / idx.length;
    expect(mean(RIGHT_EYE_CONTOUR, 0)).toBeCloseTo(EYES_MID_CROP_PX[0] - D_BAR_PX / 2, 9);
    expect(mean(LEFT_EYE_CONTOUR, 0)).toBeCloseTo(EYES_MID_CROP_PX[0] + D_BAR_PX / 2, 9);
    expect(mean(RIGHT_EYE_CONTOUR, 1)).toBeCloseTo(EYES_MID_CROP_PX[1], 9);
    expect(mean(LEFT_EYE_CONTOUR, 1)).toBeCloseTo(EYES_MID_CROP_PX[1], 9);
  });

  // Seeded sweep over roll (±0.35 rad), scale (0.4–2), shift (±100 px) and image size.
  it.each(Array.from({ length: 10 }, (_, i) => i))('is invariant to a similarity transform (seed %i)', (seed) => {
    const r = rng(seed + 1);
    const angle = (r() - 0.5) * 0.7;
    const scale = 0.4 + 1.6 * r();
    const nw = 320 + Math.floor(r() * 1600);
    const nh = 240 + Math.floor(r() * 840);
    const moved = similarityCopy(angle, scale, (r() - 0.5) * 200, (r() - 0.5) * 200, nw, nh);
    const ref = geo(FACE);
    geo(moved, nw, nh).forEach((v, i) => expect(Math.abs(v - ref[i])).toBeLessThan(1e-8));
    expect(frameOf(moved, nw, nh).rollRad).toBeCloseTo(frameOf(FACE).rollRad + angle, 9);
  });

  it('moves features only a little under small landmark noise', () => {
    const r = rng(99);
    const noisy = FACE.map((p) => ({ x: p.x + (r() - 0.5) * 0.001, y: p.y + (r() - 0.5) * 0.001, z: p.z }));
    const ref = geo(FACE);
    geo(noisy).forEach((v, i) => expect(Math.abs(v - ref[i])).toBeLessThan(1.5));
  });

  // Each degenerate input gets its reason; none produces NaN features.
  it.each([
    ['no face', null, W, H, 'no_face'],
    ['100 points', FACE.slice(0, 100), W, H, 'too_few_landmarks'],
    ['a NaN', FACE.map((p, i) => (i === 5 ? { ...p, y: NaN } : p)), W, H, 'non_finite'],
    ['an Infinity', FACE.map((p, i) => (i === 7 ? { ...p, z: Infinity } : p)), W, H, 'non_finite'],
    ['zero width', FACE, 0, H, 'bad_image_size'],
    ['NaN height', FACE, W, NaN, 'bad_image_size'],
    ['all points equal', FACE.map(() => FACE[0]), W, H, 'degenerate_eyes'],
  ] as const)('rejects %s', (_what, pts, w, h, reason) => {
    const f = normalizeFace(pts, w, h);
    expect(f.ok).toBe(false);
    if (!f.ok) expect(f.reason).toBe(reason);
  });
});

describe('extractFeatures', () => {
  it('fills every block of the schema it computes with finite values (cnn comes from the canonical network)', () => {
    const res = extractFeatures(frameOf(FACE), REC.blendshapes, CROP);
    if (!res.ok) throw new Error(res.reason);
    const own = FEATURE_BLOCKS.filter((b) => b.kind !== 'cnn');
    for (const b of own) {
      expect(res.blocks[b.name]!.length).toBe(b.size);
      expect(res.blocks[b.name]!.every(Number.isFinite)).toBe(true);
    }
    expect(res.blocks.cnn).toBeUndefined();
    expect(concatBlocks(res.blocks, own.map((b) => b.name)).length).toBe(own.reduce((s, b) => s + b.size, 0));
    expect(() => concatBlocks(res.blocks)).toThrow(/cnn/);
  });

  it('computes only the geometric blocks without blendshapes or crop', () => {
    const res = extractFeatures(frameOf(FACE));
    expect(res.ok && Object.keys(res.blocks).sort()).toEqual(['eq5', 'mesh']);
    if (res.ok) expect(() => concatBlocks(res.blocks)).toThrow(/blendshapes/);
  });

  it('rejects bad blendshapes and a wrong-sized crop', () => {
    const f = frameOf(FACE);
    expect(extractFeatures(f, REC.blendshapes.slice(0, 51))).toEqual({ ok: false, reason: 'bad_blendshapes' });
    expect(extractFeatures(f, REC.blendshapes.map((v, i) => (i === 2 ? NaN : v)))).toEqual({ ok: false, reason: 'bad_blendshapes' });
    expect(extractFeatures(f, null, new Uint8Array(99 * 100))).toEqual({ ok: false, reason: 'bad_crop' });
  });
});

describe('schema', () => {
  it('has the documented blocks and sizes', () => {
    // cnn is appended: the blocks before it keep their offsets in every existing v1 vector.
    expect(BLOCK_NAMES).toEqual(['eq5', 'mesh', 'blendshapes', 'hog', 'lbp', 'cnn']);
    expect(FEATURE_BLOCKS.map((b) => b.size)).toEqual([10, 41, 52, 4356, 13275, 256]);
    expect(blockSize('hog')).toBe(HOG_SIZE);
    expect(REGIONS.length).toBe(225);
    expect([REGIONS[0], REGIONS[64], REGIONS[120], REGIONS[176], REGIONS[224]]).toEqual([
      [0, 0, 1, 1], [0, 0, 2, 1], [0, 0, 1, 2], [0, 0, 2, 2], [6, 6, 2, 2],
    ]);
  });
});

function stepCrop(vertical: boolean): Uint8Array {
  const c = new Uint8Array(100 * 100);
  for (let y = 0; y < 100; y++) for (let x = 0; x < 100; x++) c[y * 100 + x] = (vertical ? x : y) >= 50 ? 200 : 0;
  return c;
}

describe('HoG', () => {
  it('puts a vertical edge into the horizontal-gradient bin (0) of cell columns 3 and 4 only', () => {
    const h = hogCellHistograms(stepCrop(true));
    for (let r = 0; r < 8; r++) {
      for (let c = 0; c < 8; c++) {
        for (let b = 0; b < HOG_BINS; b++) {
          const v = h[(r * 8 + c) * HOG_BINS + b];
          if (b === 0 && (c === 3 || c === 4)) expect(v).toBeGreaterThan(0);
          else expect(v).toBe(0);
        }
      }
    }
  });

  it('splits a horizontal edge evenly between bins 4 and 5 (80° and 100°)', () => {
    const h = hogCellHistograms(stepCrop(false));
    const base = (4 * 8 + 2) * HOG_BINS;
    expect(h[base + 4]).toBeGreaterThan(0);
    expect(h[base + 4]).toBeCloseTo(h[base + 5], 9);
  });

  it('stays finite (all zero) on a flat crop and below unit norm per region on a face', () => {
    expect(hogFeatures(new Uint8Array(10000).fill(77)).every((v) => v === 0)).toBe(true);
    const v = hogFeatures(CROP);
    REGIONS.forEach((_, k) => {
      const len = HOG_REGION_OFFSETS[k + 1] ?? HOG_SIZE;
      let ss = 0;
      for (let i = HOG_REGION_OFFSETS[k]; i < len; i++) ss += v[i] * v[i];
      expect(Math.sqrt(ss)).toBeLessThan(1);
      expect(Math.sqrt(ss)).toBeGreaterThan(0.9);
    });
  });
});

describe('LBP', () => {
  it('has the u2 table: 58 uniform labels, the rest 58', () => {
    expect(LBP_UNIFORM_LABEL[0]).toBe(0);
    expect(LBP_UNIFORM_LABEL[255]).toBe(57);
    expect(LBP_UNIFORM_LABEL[0b01010101]).toBe(58);
    expect(LBP_UNIFORM_LABEL.filter((l) => l === 58).length).toBe(256 - 58);
  });

  it('codes the bright side of a vertical edge as 0b11000111 and ties as 255', () => {
    const v = lbpFeatures(stepCrop(true));
    expect(v[4 * LBP_BINS + LBP_UNIFORM_LABEL[0b11000111]]).toBeCloseTo(1 / 12, 12);
    expect(v[4 * LBP_BINS + LBP_UNIFORM_LABEL[255]]).toBeCloseTo(11 / 12, 12);
  });

  it('gives histograms that sum to one', () => {
    const v = lbpFeatures(CROP);
    for (let k = 0; k < REGIONS.length; k++) {
      expect(v.subarray(k * LBP_BINS, (k + 1) * LBP_BINS).reduce((a, b) => a + b, 0)).toBeCloseTo(1, 12);
    }
  });
});

describe('applyRegionSelection', () => {
  it('slices the chosen regions in the order given', () => {
    const hog = Float64Array.from({ length: HOG_SIZE }, (_, i) => i);
    const out = applyRegionSelection(hog, 'hog', [1, 64, 224]);
    expect(out.length).toBe(HOG_BINS * (1 + 2 + 4));
    expect([out[0], out[HOG_BINS]]).toEqual([HOG_BINS, 64 * HOG_BINS]);
    const lbp = Float64Array.from({ length: 225 * LBP_BINS }, (_, i) => i);
    expect([...applyRegionSelection(lbp, 'lbp', [2])]).toEqual([...lbp.subarray(2 * LBP_BINS, 3 * LBP_BINS)]);
    expect(() => applyRegionSelection(hog, 'hog', [225])).toThrow(RangeError);
  });
});
