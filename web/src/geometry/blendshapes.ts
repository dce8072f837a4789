import { BLENDSHAPE_NAMES as NAMES } from './blendshapeNames';

/**
 * The 52 blendshape categories FaceLandmarker outputs, in its output order (index = category index),
 * from common/blendshapes.json (via ./blendshapeNames.ts, which `npm run gen:api` writes from it and
 * `npm test` checks). Names follow ARKit's; MediaPipe adds `_neutral` and has no `tongueOut`.
 * "Left"/"Right" are the performer's own left and right (ARKit convention), which appear on the
 * opposite side of an unmirrored camera image.
 */
export const BLENDSHAPE_NAMES = NAMES;

export type BlendshapeName = (typeof BLENDSHAPE_NAMES)[number];

/** Blendshape scores in [0, 1], indexed like BLENDSHAPE_NAMES. */
export type BlendshapeScores = Float32Array;

export const BLENDSHAPE_COUNT = BLENDSHAPE_NAMES.length;

const INDEX: ReadonlyMap<string, number> = new Map(BLENDSHAPE_NAMES.map((n, i) => [n, i]));

/** Index of a blendshape by name, or -1 when the name is not one of the 52. */
export function blendshapeIndex(name: string): number {
  return INDEX.get(name) ?? -1;
}

/** Score of one named blendshape from a scores array (0 when the array is empty). */
export function blendshape(scores: ArrayLike<number>, name: BlendshapeName): number {
  return scores[INDEX.get(name)!] ?? 0;
}
