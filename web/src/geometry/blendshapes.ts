import names from '../../../common/blendshapes.json' with { type: 'json' };

// The compiler's view of the list: a JSON import is typed string[], so the names are spelt out here
// too, only so that BlendshapeName is their union and a misspelt name is a type error. fromJson
// holds them to the JSON file (the one list, which Python reads too) when this module loads.
const TYPED_NAMES = [
  '_neutral', 'browDownLeft', 'browDownRight', 'browInnerUp', 'browOuterUpLeft', 'browOuterUpRight',
  'cheekPuff', 'cheekSquintLeft', 'cheekSquintRight', 'eyeBlinkLeft', 'eyeBlinkRight',
  'eyeLookDownLeft', 'eyeLookDownRight', 'eyeLookInLeft', 'eyeLookInRight', 'eyeLookOutLeft',
  'eyeLookOutRight', 'eyeLookUpLeft', 'eyeLookUpRight', 'eyeSquintLeft', 'eyeSquintRight',
  'eyeWideLeft', 'eyeWideRight', 'jawForward', 'jawLeft', 'jawOpen', 'jawRight', 'mouthClose',
  'mouthDimpleLeft', 'mouthDimpleRight', 'mouthFrownLeft', 'mouthFrownRight', 'mouthFunnel',
  'mouthLeft', 'mouthLowerDownLeft', 'mouthLowerDownRight', 'mouthPressLeft', 'mouthPressRight',
  'mouthPucker', 'mouthRight', 'mouthRollLower', 'mouthRollUpper', 'mouthShrugLower',
  'mouthShrugUpper', 'mouthSmileLeft', 'mouthSmileRight', 'mouthStretchLeft', 'mouthStretchRight',
  'mouthUpperUpLeft', 'mouthUpperUpRight', 'noseSneerLeft', 'noseSneerRight',
] as const;

function fromJson(json: readonly string[]): typeof TYPED_NAMES {
  if (json.length !== TYPED_NAMES.length || json.some((n, i) => n !== TYPED_NAMES[i])) {
    throw new Error('web/src/geometry/blendshapes.ts TYPED_NAMES differs from common/blendshapes.json: change both');
  }
  return json as readonly string[] as typeof TYPED_NAMES;
}

/**
 * The 52 blendshape categories FaceLandmarker outputs, in its output order (index = category index),
 * from common/blendshapes.json. Names follow ARKit's; MediaPipe adds `_neutral` and has no `tongueOut`.
 * "Left"/"Right" are the performer's own left and right (ARKit convention), which appear on the
 * opposite side of an unmirrored camera image.
 */
export const BLENDSHAPE_NAMES = fromJson(names);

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
