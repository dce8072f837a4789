/**
 * Inference side of the region selection (seed 000 eq. 6-8): the selection itself is trained in
 * Python (recognition/features/selection.py); a model ships the kept region indices and this
 * slices them out. Port of apply_region_selection.
 */
import { HOG_REGION_OFFSETS, HOG_REGION_SIZES, LBP_BINS, REGIONS } from './appearance';

/**
 * The values of the chosen regions of a `hog` or `lbp` block, concatenated in the order given.
 * @throws RangeError for a region index outside 0..224.
 */
export function applyRegionSelection(block: Float64Array, blockName: 'hog' | 'lbp', regionIndices: readonly number[]): Float64Array {
  const size = (r: number) => (blockName === 'hog' ? HOG_REGION_SIZES[r] : LBP_BINS);
  const offset = (r: number) => (blockName === 'hog' ? HOG_REGION_OFFSETS[r] : r * LBP_BINS);
  let total = 0;
  for (const r of regionIndices) {
    if (!Number.isInteger(r) || r < 0 || r >= REGIONS.length) throw new RangeError(`region ${r} outside 0..${REGIONS.length - 1}`);
    total += size(r);
  }
  const out = new Float64Array(total);
  let o = 0;
  for (const r of regionIndices) {
    out.set(block.subarray(offset(r), offset(r) + size(r)), o);
    o += size(r);
  }
  return out;
}
