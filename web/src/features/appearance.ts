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
// LBP neighbours p = 0..7 as [dy, dx]; the order fixes the bit weights.
const LBP_NEIGHBOURS = [[0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0], [1, 1]] as const;

/** HoG cell histograms, flat [(row·8 + col)·9 + bin], magnitude votes, unnormalised. */
export function hogCellHistograms(crop: GreyCrop): Float64Array {
  const S = CROP_SIZE_PX;
  const o = GRID_ORIGIN_PX;
  const hist = new Float64Array(GRID_CELLS * GRID_CELLS * HOG_BINS);
  const binWidth = Math.PI / HOG_BINS;
  for (let yy = 0; yy < N_PX; yy++) {
    const y = o + yy;
    const cellRow = Math.floor(yy / CELL_PX);
    for (let xx = 0; xx < N_PX; xx++) {
      const x = o + xx;
      const gx = crop[y * S + x + 1] - crop[y * S + x - 1];
      const gy = crop[(y + 1) * S + x] - crop[(y - 1) * S + x];
      const mag = Math.sqrt(gx * gx + gy * gy);
      let theta = Math.atan2(gy, gx);
      if (theta < 0) theta += Math.PI;
      const pos = theta / binWidth;
      const f0 = Math.floor(pos);
      const f = pos - f0;
      const b0 = ((f0 % HOG_BINS) + HOG_BINS) % HOG_BINS;
      const b1 = (b0 + 1) % HOG_BINS;
      const base = (cellRow * GRID_CELLS + Math.floor(xx / CELL_PX)) * HOG_BINS;
      hist[base + b0] += (1 - f) * mag;
      hist[base + b1] += f * mag;
    }
  }
  return hist;
}

/** The `hog` block (HOG_SIZE values) of a 100×100 grey crop. */
export function hogFeatures(crop: GreyCrop): Float64Array {
  const cells = hogCellHistograms(crop);
  const out = new Float64Array(HOG_SIZE);
  REGIONS.forEach(([r0, c0, rows, cols], k) => {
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
  });
  return out;
}

/** u2 LBP labels (0..58) of the described 96×96 area, row-major. */
export function lbpLabels(crop: GreyCrop): Uint8Array {
  const S = CROP_SIZE_PX;
  const o = GRID_ORIGIN_PX;
  const labels = new Uint8Array(N_PX * N_PX);
  for (let yy = 0; yy < N_PX; yy++) {
    for (let xx = 0; xx < N_PX; xx++) {
      const y = o + yy;
      const x = o + xx;
      const centre = crop[y * S + x];
      let code = 0;
      for (let p = 0; p < 8; p++) {
        const [dy, dx] = LBP_NEIGHBOURS[p];
        if (crop[(y + dy) * S + x + dx] >= centre) code |= 1 << p;
      }
      labels[yy * N_PX + xx] = LBP_UNIFORM_LABEL[code];
    }
  }
  return labels;
}

/** The `lbp` block (LBP_SIZE values) of a 100×100 grey crop: per-region label fractions. */
export function lbpFeatures(crop: GreyCrop): Float64Array {
  const labels = lbpLabels(crop);
  const cellCounts = new Float64Array(GRID_CELLS * GRID_CELLS * LBP_BINS);
  for (let yy = 0; yy < N_PX; yy++) {
    for (let xx = 0; xx < N_PX; xx++) {
      const cell = Math.floor(yy / CELL_PX) * GRID_CELLS + Math.floor(xx / CELL_PX);
      cellCounts[cell * LBP_BINS + labels[yy * N_PX + xx]] += 1;
    }
  }
  const out = new Float64Array(LBP_SIZE);
  REGIONS.forEach(([r0, c0, rows, cols], k) => {
    const pixels = rows * cols * CELL_PX * CELL_PX;
    for (let b = 0; b < LBP_BINS; b++) {
      let n = 0;
      for (let r = r0; r < r0 + rows; r++) for (let c = c0; c < c0 + cols; c++) n += cellCounts[(r * GRID_CELLS + c) * LBP_BINS + b];
      out[k * LBP_BINS + b] = n / pixels;
    }
  });
  return out;
}
