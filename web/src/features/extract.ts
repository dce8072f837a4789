/** extractFeatures: every feature block of one face (port of recognition/features/extract.py). */
import { BLENDSHAPE_COUNT } from '../geometry/blendshapes';
import { hogFeatures, isValidCrop, lbpFeatures, type GreyCrop } from './appearance';
import { geometricEq5, meshFeatures } from './geometry';
import type { FaceFrame, FeatureFailure } from './normalize';
import { BLOCK_NAMES, type BlockName } from './schema';

/** Computed blocks by name; `eq5` and `mesh` always, the others when their input was given. */
export type FeatureBlocks = { readonly [K in 'eq5' | 'mesh']: Float64Array } & {
  readonly [K in 'blendshapes' | 'hog' | 'lbp']?: Float64Array;
};

/** Successful extraction. */
export interface FeatureSuccess {
  readonly ok: true;
  readonly blocks: FeatureBlocks;
}

/**
 * The feature blocks of one face.
 * @param frame from normalizeFace.
 * @param blendshapes 52 scores in FaceLandmarker order, or null to skip the block.
 * @param crop the 100×100 grey crop made with frame.matrixPxToCrop, or null to skip `hog`/`lbp`.
 * @returns the blocks, or a failure: bad_blendshapes (count or non-finite), bad_crop.
 */
export function extractFeatures(
  frame: FaceFrame,
  blendshapes: ArrayLike<number> | null = null,
  crop: GreyCrop | null = null,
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
    blocks.hog = hogFeatures(crop);
    blocks.lbp = lbpFeatures(crop);
  }
  return { ok: true, blocks: blocks as FeatureBlocks };
}

/** The named blocks concatenated in the order given; throws when one was not computed. */
export function concatBlocks(blocks: FeatureBlocks, names: readonly BlockName[] = BLOCK_NAMES): Float64Array {
  const parts = names.map((n) => {
    const v = blocks[n];
    if (!v) throw new Error(`feature block '${n}' was not computed`);
    return v;
  });
  const out = new Float64Array(parts.reduce((s, p) => s + p.length, 0));
  let o = 0;
  for (const p of parts) {
    out.set(p, o);
    o += p.length;
  }
  return out;
}
