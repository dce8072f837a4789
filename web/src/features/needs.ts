/**
 * Which crop regions a model actually reads: a model with a region selection (inputTransform
 * .selectedIndices) reads only some of its input vector, so the worker computes only those regions
 * of `hog` and `lbp` (extractFeatures' `needs`) and skips a block, or the crop, that it never reads.
 */
import { HOG_REGION_OFFSETS, HOG_REGION_SIZES, LBP_BINS, REGIONS } from './appearance';
import type { AppearanceNeeds } from './extract';
import { blockSize, type BlockName } from './schema';

// hog index → region (the hog block's regions have different sizes).
const HOG_INDEX_REGION: Uint8Array = (() => {
  const t = new Uint8Array(HOG_REGION_OFFSETS[REGIONS.length - 1] + HOG_REGION_SIZES[REGIONS.length - 1]);
  REGIONS.forEach((_, k) => t.fill(k, HOG_REGION_OFFSETS[k], HOG_REGION_OFFSETS[k] + HOG_REGION_SIZES[k]));
  return t;
})();

/**
 * The regions of `hog` and `lbp` that a model reads.
 * @param blocks the model's blocks, in the order its input vector concatenates them.
 * @param selected ascending indices into that vector the model reads, or null for all of them.
 * @returns null when every value is read (no selection); else per block the ascending region
 *   indices (empty for a block the model has but never reads, and for a block it does not have).
 */
export function neededRegions(blocks: readonly BlockName[], selected: ArrayLike<number> | null): AppearanceNeeds | null {
  if (selected === null) return null;
  const hog = new Set<number>();
  const lbp = new Set<number>();
  let start = 0;
  let j = 0;
  for (const name of blocks) {
    const end = start + blockSize(name);
    for (; j < selected.length && selected[j] < end; j++) {
      const i = selected[j] - start;
      if (i < 0) continue;
      if (name === 'hog') hog.add(HOG_INDEX_REGION[i]);
      else if (name === 'lbp') lbp.add(Math.floor(i / LBP_BINS));
    }
    start = end;
  }
  const sorted = (s: Set<number>) => [...s].sort((a, b) => a - b);
  return { hog: sorted(hog), lbp: sorted(lbp) };
}
