/**
 * HoG and LBP blocks on the 100×100 grey crop — exact port of recognition/features/appearance.py,
 * whose docstring is the specification (grid, region order, gradient, binning, normalisation, LBP
 * neighbour order and u2 mapping). Pure: runs in the worker and in Node.
 */
import { CROP_SIZE_PX } from './normalize';

/** Patches per side of the grid. */
export const GRID_CELLS = 8;
/** Patch (cell) side, px. */
export const CELL_PX = 12;
/** First described row/column of the crop; the 2 px margin gives every pixel neighbours. */
export const GRID_ORIGIN_PX = 2;
/** Unsigned orientation bins, bin b centred on b·20°. */
export const HOG_BINS = 9;
/** Damping in the region L2 normalisation, gradient units. */
export const HOG_EPS = 1;
/** u2 LBP labels: 58 uniform codes + 1 for the rest. */
export const LBP_BINS = 59;

/** A region of the grid: [row0, col0, rows, cols] in cells. */
export type Region = readonly [number, number, number, number];

function makeRegions(): Region[] {
  const out: Region[] = [];
  for (const [rows, cols] of [[1, 1], [2, 1], [1, 2], [2, 2]] as const) {
    for (let r = 0; r <= GRID_CELLS - rows; r++) for (let c = 0; c <= GRID_CELLS - cols; c++) out.push([r, c, rows, cols]);
  }
  return out;
}

/** All 225 regions in block order: 1×1, then 2×1 (2 tall), then 1×2, then 2×2, each row-major. */
export const REGIONS: readonly Region[] = makeRegions();
/** Values each region contributes to the `hog` block. */
export const HOG_REGION_SIZES: readonly number[] = REGIONS.map(([, , rows, cols]) => rows * cols * HOG_BINS);
/** Offset of each region's values in the `hog` block. */
export const HOG_REGION_OFFSETS: readonly number[] = HOG_REGION_SIZES.map(
  (_, k) => HOG_REGION_SIZES.slice(0, k).reduce((a, b) => a + b, 0),
);
/** Size of the `hog` block (4356). */
export const HOG_SIZE = HOG_REGION_SIZES.reduce((a, b) => a + b, 0);
/** Size of the `lbp` block (13275). */
export const LBP_SIZE = REGIONS.length * LBP_BINS;

function makeUniformTable(): Uint8Array {
  const table = new Uint8Array(256).fill(LBP_BINS - 1);
  let label = 0;
  for (let code = 0; code < 256; code++) {
    let transitions = 0;
    for (let k = 0; k < 8; k++) if (((code >> k) & 1) !== ((code >> ((k + 1) % 8)) & 1)) transitions++;
    if (transitions <= 2) table[code] = label++;
  }
  return table;
}

/** LBP code (0..255) → u2 label (0..58). */
export const LBP_UNIFORM_LABEL: Uint8Array = makeUniformTable();

/** A 100×100 grey crop, row-major, row = y (what crop.ts produces). */
export type GreyCrop = Uint8Array | Uint8ClampedArray;

/** True when `crop` has the size the appearance blocks need. */
export function isValidCrop(crop: ArrayLike<number>): boolean {
  return crop.length === CROP_SIZE_PX * CROP_SIZE_PX;
}

const N_PX = GRID_CELLS * CELL_PX;
const N_CELLS = GRID_CELLS * GRID_CELLS;
// LBP neighbours p = 0..7 as [dy, dx]; the order fixes the bit weights (unrolled in lbpCode).
// [[0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0], [1, 1]]

/**
 * Regions of the grid to compute: ascending region indices (into REGIONS), or null for all 225.
 * Values of the regions left out are 0 (finite), so a model that never reads them sees a vector of
 * the right length; the computed regions are bit-identical to the full computation.
 */
export type RegionSubset = readonly number[] | null;

/** Mask (GRID_CELLS² entries, 1 = needed) of the cells that `regions` cover; every cell for null. */
export function cellsOfRegions(regions: RegionSubset): Uint8Array {
  const mask = new Uint8Array(N_CELLS);
  if (regions === null) return mask.fill(1);
  for (const k of regions) {
    const reg = REGIONS[k];
    if (!reg) throw new RangeError(`region ${k} outside 0..${REGIONS.length - 1}`);
    const [r0, c0, rows, cols] = reg;
    for (let r = r0; r < r0 + rows; r++) for (let c = c0; c < c0 + cols; c++) mask[r * GRID_CELLS + c] = 1;
  }
  return mask;
}

const ALL_REGIONS: readonly number[] = REGIONS.map((_, k) => k);
const ALL_CELLS = cellsOfRegions(null);

interface HogLut {
  readonly bin: Uint8Array;
  readonly w0: Float64Array;
  readonly w1: Float64Array;
}
let hogLutCache: HogLut | null = null;

/**
 * The per-pixel vote for every integer gradient (gx, gy) in [-255, 255]², at index
 * (gx + 255)·511 + (gy + 255): lower bin b0 and the votes (1 − f)·|g| to b0 and f·|g| to b0 + 1,
 * computed once with exactly the per-pixel formula (so the sums are bit-identical to it).
 */
function hogLut(): HogLut {
  if (hogLutCache) return hogLutCache;
  const n = 511 * 511;
  const bin = new Uint8Array(n);
  const w0 = new Float64Array(n);
  const w1 = new Float64Array(n);
  const binWidth = Math.PI / HOG_BINS;
  for (let gx = -255; gx <= 255; gx++) {
    for (let gy = -255; gy <= 255; gy++) {
      const g = (gx + 255) * 511 + (gy + 255);
      const mag = Math.sqrt(gx * gx + gy * gy);
      let theta = Math.atan2(gy, gx);
      if (theta < 0) theta += Math.PI;
      const pos = theta / binWidth;
      const f0 = Math.floor(pos);
      const f = pos - f0;
      bin[g] = ((f0 % HOG_BINS) + HOG_BINS) % HOG_BINS;
      w0[g] = (1 - f) * mag;
      w1[g] = f * mag;
    }
  }
  hogLutCache = { bin, w0, w1 };
  return hogLutCache;
}

/** Build HoG's lookup tables now (~15 ms once per thread) instead of on the first crop. */
export function prepareHog(): void {
  hogLut();
}

/**
 * HoG cell histograms, flat [(row·8 + col)·9 + bin], magnitude votes, unnormalised.
 * @param cells optional mask from cellsOfRegions: cells left out stay 0.
 */
export function hogCellHistograms(crop: GreyCrop, cells: Uint8Array = ALL_CELLS): Float64Array {
  const S = CROP_SIZE_PX;
  const o = GRID_ORIGIN_PX;
  const hist = new Float64Array(N_CELLS * HOG_BINS);
  const lut = hogLut();
  // Cell by cell; within a cell the pixels are visited in the same (row-major) order as a sweep of
  // the whole grid, so every bin sums the same terms in the same order.
  for (let cell = 0; cell < N_CELLS; cell++) {
    if (!cells[cell]) continue;
    const base = cell * HOG_BINS;
    const y0 = o + Math.floor(cell / GRID_CELLS) * CELL_PX;
    const x0 = o + (cell % GRID_CELLS) * CELL_PX;
    for (let y = y0; y < y0 + CELL_PX; y++) {
      const row = y * S;
      for (let x = x0; x < x0 + CELL_PX; x++) {
        const i = row + x;
        const g = (crop[i + 1] - crop[i - 1] + 255) * 511 + (crop[i + S] - crop[i - S] + 255);
        const b0 = lut.bin[g];
        hist[base + b0] += lut.w0[g];
        hist[base + (b0 + 1 === HOG_BINS ? 0 : b0 + 1)] += lut.w1[g];
      }
    }
  }
  return hist;
}

/**
 * The `hog` block (HOG_SIZE values) of a 100×100 grey crop.
 * @param regions optional subset of regions to compute (see RegionSubset); the others are 0.
 */
export function hogFeatures(crop: GreyCrop, regions: RegionSubset = null): Float64Array {
  const cells = hogCellHistograms(crop, regions === null ? ALL_CELLS : cellsOfRegions(regions));
  const out = new Float64Array(HOG_SIZE);
  for (const k of regions ?? ALL_REGIONS) {
    const [r0, c0, rows, cols] = REGIONS[k];
    let o = HOG_REGION_OFFSETS[k];
    const start = o;
    let ss = 0;
    for (let r = r0; r < r0 + rows; r++) {
      for (let c = c0; c < c0 + cols; c++) {
        const base = (r * GRID_CELLS + c) * HOG_BINS;
        for (let b = 0; b < HOG_BINS; b++) {
          const v = cells[base + b];
          out[o++] = v;
          ss += v * v;
        }
      }
    }
    const inv = 1 / Math.sqrt(ss + HOG_EPS * HOG_EPS);
    for (let i = start; i < o; i++) out[i] *= inv;
  }
  return out;
}

/** LBP code (0..255) of pixel `i` (flat index into a 100-wide crop). */
function lbpCode(crop: GreyCrop, i: number): number {
  const S = CROP_SIZE_PX;
  const c = crop[i];
  return (
    (crop[i + 1] >= c ? 1 : 0) |
    (crop[i - S + 1] >= c ? 2 : 0) |
    (crop[i - S] >= c ? 4 : 0) |
    (crop[i - S - 1] >= c ? 8 : 0) |
    (crop[i - 1] >= c ? 16 : 0) |
    (crop[i + S - 1] >= c ? 32 : 0) |
    (crop[i + S] >= c ? 64 : 0) |
    (crop[i + S + 1] >= c ? 128 : 0)
  );
}

/** u2 LBP labels (0..58) of the described 96×96 area, row-major. */
export function lbpLabels(crop: GreyCrop): Uint8Array {
  const S = CROP_SIZE_PX;
  const o = GRID_ORIGIN_PX;
  const labels = new Uint8Array(N_PX * N_PX);
  for (let yy = 0; yy < N_PX; yy++) {
    const row = (o + yy) * S + o;
    for (let xx = 0; xx < N_PX; xx++) labels[yy * N_PX + xx] = LBP_UNIFORM_LABEL[lbpCode(crop, row + xx)];
  }
  return labels;
}

/**
 * The `lbp` block (LBP_SIZE values) of a 100×100 grey crop: per-region label fractions.
 * @param regions optional subset of regions to compute (see RegionSubset); the others are 0.
 */
export function lbpFeatures(crop: GreyCrop, regions: RegionSubset = null): Float64Array {
  const S = CROP_SIZE_PX;
  const o = GRID_ORIGIN_PX;
  const cells = regions === null ? ALL_CELLS : cellsOfRegions(regions);
  // Integer counts: exact whatever the order.
  const cellCounts = new Int32Array(N_CELLS * LBP_BINS);
  for (let cell = 0; cell < N_CELLS; cell++) {
    if (!cells[cell]) continue;
    const base = cell * LBP_BINS;
    const y0 = o + Math.floor(cell / GRID_CELLS) * CELL_PX;
    const x0 = o + (cell % GRID_CELLS) * CELL_PX;
    for (let y = y0; y < y0 + CELL_PX; y++) {
      for (let x = x0, i = y * S + x0; x < x0 + CELL_PX; x++, i++) cellCounts[base + LBP_UNIFORM_LABEL[lbpCode(crop, i)]]++;
    }
  }
  const out = new Float64Array(LBP_SIZE);
  for (const k of regions ?? ALL_REGIONS) {
    const [r0, c0, rows, cols] = REGIONS[k];
    const pixels = rows * cols * CELL_PX * CELL_PX;
    for (let b = 0; b < LBP_BINS; b++) {
      let n = 0;
      for (let r = r0; r < r0 + rows; r++) for (let c = c0; c < c0 + cols; c++) n += cellCounts[(r * GRID_CELLS + c) * LBP_BINS + b];
      out[k * LBP_BINS + b] = n / pixels;
    }
  }
  return out;
}
