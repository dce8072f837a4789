/** extractFeatures: every feature block of one face (port of recognition/features/extract.py). */
import { BLENDSHAPE_COUNT } from '../geometry/blendshapes';
import { HOG_SIZE, LBP_SIZE, hogFeatures, isValidCrop, lbpFeatures, type GreyCrop, type RegionSubset } from './appearance';
import { geometricEq5, meshFeatures } from './geometry';
import type { FaceFrame, FeatureFailure } from './normalize';
import { BLOCK_NAMES, type BlockName } from './schema';

/**
 * Computed blocks by name; `eq5` and `mesh` always, the others when their input was given (`cnn`
 * is added by the pipeline from the canonical network's latest embedding, never by extractFeatures).
 */
export type FeatureBlocks = { readonly [K in 'eq5' | 'mesh']: Float64Array } & {
  readonly [K in 'blendshapes' | 'hog' | 'lbp' | 'cnn']?: Float64Array;
};

/** Successful extraction. */
export interface FeatureSuccess {
  readonly ok: true;
  readonly blocks: FeatureBlocks;
}

/**
 * What of the crop blocks to compute (a model reads only some of its inputs): per block the
 * regions (RegionSubset: ascending indices into REGIONS, null for all). Values outside them are 0.
 * Built from a model's selection by neededRegions (needs.ts).
 */
export interface AppearanceNeeds {
  readonly hog: RegionSubset;
  readonly lbp: RegionSubset;
}

/** True when `needs` asks for no crop value at all (the crop itself can then be skipped). */
export function needsNoCrop(needs: AppearanceNeeds | null | undefined): boolean {
  return needs != null && needs.hog !== null && needs.hog.length === 0 && needs.lbp !== null && needs.lbp.length === 0;
}

/**
 * The feature blocks of one face.
 * @param frame from normalizeFace.
 * @param blendshapes 52 scores in FaceLandmarker order, or null to skip the block.
 * @param crop the 100×100 grey crop made with frame.matrixPxToCrop, or null to skip `hog`/`lbp`
 *   (with `needs` that reads no crop value, null still gives both blocks, all 0).
 * @param needs optional: compute only these regions of `hog` and `lbp` (the rest 0, bit-identical
 *   where computed); a block with no region needed is never computed. Null/absent: everything.
 * @returns the blocks, or a failure: bad_blendshapes (count or non-finite), bad_crop.
 */
export function extractFeatures(
  frame: FaceFrame,
  blendshapes: ArrayLike<number> | null = null,
  crop: GreyCrop | null = null,
  needs: AppearanceNeeds | null = null,
): FeatureSuccess | FeatureFailure {
  const blocks: { -readonly [K in BlockName]?: Float64Array } = {
    eq5: geometricEq5(frame.landmarksCropPx),
    mesh: meshFeatures(frame.landmarksCropPx),
  };
  if (blendshapes != null) {
    if (blendshapes.length !== BLENDSHAPE_COUNT) return { ok: false, reason: 'bad_blendshapes' };
    const b = Float64Array.from(blendshapes);
    if (!b.every(Number.isFinite)) return { ok: false, reason: 'bad_blendshapes' };
    blocks.blendshapes = b;
  }
  if (crop != null) {
    if (!isValidCrop(crop)) return { ok: false, reason: 'bad_crop' };
    blocks.hog = needs?.hog?.length === 0 ? new Float64Array(HOG_SIZE) : hogFeatures(crop, needs ? needs.hog : null);
    blocks.lbp = needs?.lbp?.length === 0 ? new Float64Array(LBP_SIZE) : lbpFeatures(crop, needs ? needs.lbp : null);
  } else if (needsNoCrop(needs)) {
    blocks.hog = new Float64Array(HOG_SIZE);
    blocks.lbp = new Float64Array(LBP_SIZE);
  }
  return { ok: true, blocks: blocks as FeatureBlocks };
}

/**
 * The named blocks concatenated in the order given; throws when one was not computed.
 * @param out optional buffer to fill (reused across frames); a subarray of it is returned, and a
 *   new array when it is too short.
 */
export function concatBlocks(blocks: FeatureBlocks, names: readonly BlockName[] = BLOCK_NAMES, out?: Float64Array): Float64Array {
  const parts = names.map((n) => {
    const v = blocks[n];
    if (!v) throw new Error(`feature block '${n}' was not computed`);
    return v;
  });
  const total = parts.reduce((s, p) => s + p.length, 0);
  const dst = out && out.length >= total ? out.subarray(0, total) : new Float64Array(total);
  let o = 0;
  for (const p of parts) {
    dst.set(p, o);
    o += p.length;
  }
  return dst;
}
