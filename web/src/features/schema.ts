/**
 * The versioned feature schema (port of recognition/features/schema.py): named blocks, their
 * sizes and their order in a full vector. A model records the version and the blocks it used.
 */
import { BLENDSHAPE_COUNT } from '../geometry/blendshapes';
import { HOG_SIZE, LBP_SIZE } from './appearance';
import { EQ5_NAMES, MESH_NAMES } from './geometry';

/**
 * Bumped whenever a definition changes any value. A new block (cnn) is additive: no existing
 * block's values or order change, so v1 models and recordings read exactly as before.
 */
export const FEATURE_SCHEMA_VERSION = 1;

/**
 * Size of the `cnn` block: face-api FaceExpressionNet's pooled last-conv embedding (the 256 values
 * its FC layer reads), the ONNX output `features` of models/canonical/face_expression.onnx.
 */
export const CNN_FEATURE_SIZE = 256;

/** The block names, in full-vector order. */
export const BLOCK_NAMES = ['eq5', 'mesh', 'blendshapes', 'hog', 'lbp', 'cnn'] as const;
/** One block's name. */
export type BlockName = (typeof BLOCK_NAMES)[number];

/** One block: `size` values computed from `kind`. */
export interface FeatureBlock {
  readonly name: BlockName;
  readonly size: number;
  /** What it is computed from; `cnn` comes from the canonical network's worker, not extractFeatures. */
  readonly kind: 'landmarks' | 'blendshapes' | 'crop' | 'cnn';
}

/** All blocks, in the order a full feature vector concatenates them. */
export const FEATURE_BLOCKS: readonly FeatureBlock[] = [
  { name: 'eq5', size: EQ5_NAMES.length, kind: 'landmarks' },
  { name: 'mesh', size: MESH_NAMES.length, kind: 'landmarks' },
  { name: 'blendshapes', size: BLENDSHAPE_COUNT, kind: 'blendshapes' },
  { name: 'hog', size: HOG_SIZE, kind: 'crop' },
  { name: 'lbp', size: LBP_SIZE, kind: 'crop' },
  { name: 'cnn', size: CNN_FEATURE_SIZE, kind: 'cnn' },
];

/** Number of values in block `name`. */
export function blockSize(name: BlockName): number {
  return FEATURE_BLOCKS.find((b) => b.name === name)!.size;
}

/**
 * Which recogniser features the worker computes: none (nothing needs them yet), the geometric
 * blocks (eq5, mesh, blendshapes), or all of them including the crop's HoG and LBP.
 */
export type FeatureMode = 'off' | 'geometry' | 'all';
