// Computing only the regions a model reads: equal to the full computation wherever it is read.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { seededRandom } from '../testing/random';
import {
  blockSize,
  cellsOfRegions,
  concatBlocks,
  extractFeatures,
  GRID_CELLS,
  hogFeatures,
  HOG_REGION_OFFSETS,
  HOG_REGION_SIZES,
  HOG_SIZE,
  LBP_BINS,
  lbpFeatures,
  LBP_SIZE,
  neededRegions,
  normalizeFace,
  REGIONS,
  type BlockName,
  type FaceFrame,
} from './index';

const REC = JSON.parse(readFileSync(path.resolve(import.meta.dirname, '../../../tests/vectors/astronaut_landmarks.json'), 'utf8')) as {
  image_width_px: number;
  image_height_px: number;
  landmarks_normalized: number[][];
  blendshapes: number[];
  crop_grey_b64: string;
};
const FRAME = normalizeFace(REC.landmarks_normalized.map(([x, y, z]) => ({ x, y, z })), REC.image_width_px, REC.image_height_px) as FaceFrame;
const ALL: BlockName[] = ['eq5', 'mesh', 'blendshapes', 'hog', 'lbp'];
const D = ALL.reduce((s, b) => s + blockSize(b), 0);

/** Random crops of different character: noise, smooth, flat patches, the real face crop. */
function randomCrop(r: () => number, kind: number): Uint8Array {
  if (kind === 3) return new Uint8Array(Buffer.from(REC.crop_grey_b64, 'base64'));
  const c = new Uint8Array(100 * 100);
  const fx = 0.05 + r() * 0.3;
  for (let i = 0; i < c.length; i++) {
    const x = i % 100;
    const y = Math.floor(i / 100);
    c[i] = kind === 0 ? Math.floor(r() * 256) : kind === 1 ? Math.floor(128 + 90 * Math.sin(fx * x + 0.7 * fx * y) + 20 * r()) : x < 50 === y < 40 ? 40 : 200;
  }
  return c;
}

/** Ascending random indices into the full vector: some geometry, some of each crop block's values. */
function randomSelection(r: () => number, pHog: number, pLbp: number): Int32Array {
  const out: number[] = [];
  const hogStart = blockSize('eq5') + blockSize('mesh') + blockSize('blendshapes');
  const lbpStart = hogStart + HOG_SIZE;
  for (let i = 0; i < D; i++) {
    const p = i < hogStart ? 0.3 : i < lbpStart ? pHog : pLbp;
    if (r() < p) out.push(i);
  }
  return Int32Array.from(out);
}

describe('neededRegions', () => {
  it('maps selected indices to the regions of hog and lbp that hold them', () => {
    const hogStart = 10 + 41 + 52;
    const lbpStart = hogStart + HOG_SIZE;
    const sel = [0, 5, hogStart + HOG_REGION_OFFSETS[3], hogStart + HOG_REGION_OFFSETS[200] + HOG_REGION_SIZES[200] - 1, lbpStart + 7 * LBP_BINS + 58];
    expect(neededRegions(ALL, sel)).toEqual({ hog: [3, 200], lbp: [7] });
    expect(neededRegions(ALL, [0, 1, 2])).toEqual({ hog: [], lbp: [] });
    expect(neededRegions(ALL, null)).toBeNull();
    // Block order is the model's, not the schema's default.
    expect(neededRegions(['lbp', 'eq5'], [LBP_BINS, LBP_SIZE + 3])).toEqual({ hog: [], lbp: [1] });
  });

  it('lists the cells a set of regions covers', () => {
    const m = cellsOfRegions([REGIONS.findIndex(([r, c, h, w]) => r === 2 && c === 3 && h === 2 && w === 2)]);
    expect([...m.keys()].filter((i) => m[i])).toEqual([2 * GRID_CELLS + 3, 2 * GRID_CELLS + 4, 3 * GRID_CELLS + 3, 3 * GRID_CELLS + 4]);
    expect(cellsOfRegions(null).every((v) => v === 1)).toBe(true);
  });
});

describe('pruned appearance features', () => {
  it('equal the full features at every selected index (random crops, random selections)', () => {
    const r = seededRandom(42);
    for (let trial = 0; trial < 24; trial++) {
      const crop = randomCrop(r, trial % 4);
      const pHog = [0, 0.002, 0.02, 0.3, 1][trial % 5];
      const pLbp = [0, 0.001, 0.05, 0][trial % 4];
      const sel = randomSelection(r, pHog, pLbp);
      const needs = neededRegions(ALL, sel);
      const full = extractFeatures(FRAME, REC.blendshapes, crop);
      const pruned = extractFeatures(FRAME, REC.blendshapes, crop, needs);
      if (!full.ok || !pruned.ok) throw new Error('extraction failed');
      const a = concatBlocks(full.blocks, ALL);
      const b = concatBlocks(pruned.blocks, ALL);
      expect(b.length).toBe(D);
      for (const i of sel) if (!Object.is(a[i], b[i])) expect.fail(`trial ${trial}: index ${i}: pruned ${b[i]}, full ${a[i]}`);
      // Unread positions are 0 (finite); read regions are complete.
      expect(b.every(Number.isFinite)).toBe(true);
    }
  });

  it('computes whole regions bit-identically and leaves the others 0', () => {
    const r = seededRandom(7);
    const crop = randomCrop(r, 1);
    const regions = REGIONS.map((_, k) => k).filter(() => r() < 0.3);
    const fullHog = hogFeatures(crop);
    const hog = hogFeatures(crop, regions);
    const fullLbp = lbpFeatures(crop);
    const lbp = lbpFeatures(crop, regions);
    REGIONS.forEach((_, k) => {
      const on = regions.includes(k);
      for (let i = HOG_REGION_OFFSETS[k]; i < HOG_REGION_OFFSETS[k] + HOG_REGION_SIZES[k]; i++) expect(hog[i]).toBe(on ? fullHog[i] : 0);
      for (let i = k * LBP_BINS; i < (k + 1) * LBP_BINS; i++) expect(lbp[i]).toBe(on ? fullLbp[i] : 0);
    });
  });

  it('needs no crop when no crop value is read', () => {
    const res = extractFeatures(FRAME, REC.blendshapes, null, { hog: [], lbp: [] });
    expect(res.ok && res.blocks.hog!.every((v) => v === 0) && res.blocks.lbp!.length === LBP_SIZE).toBe(true);
    // Without needs, no crop still means no crop blocks.
    const plain = extractFeatures(FRAME, REC.blendshapes, null);
    expect(plain.ok && plain.blocks.hog).toBeUndefined();
  });
});
