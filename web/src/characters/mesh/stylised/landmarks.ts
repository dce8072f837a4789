/**
 * The named landmarks a stylised character carries: the landmark groups the human features use
 * (features/landmarks.ts: eye contours, brow tops, upper and lower lids, the single eq. 5 points),
 * each point keyed by its MediaPipe index so a later step can lay a character's projected points
 * into a 478-point array and run the very same feature code on it. Pure: no three.js, no DOM.
 *
 * Sides are anatomical, as in features/landmarks.ts: "right" is the character's own right (−x,
 * screen-left), which is where a performer's right eye lies in an unmirrored camera image.
 *
 * Each point has an anchor (which part of the face it sits on, and where); the geometry resolves
 * anchors to one fixed vertex per point.
 */
import * as human from '../../../features/landmarks';

/** Own side of the face: +1 = own left (+x), −1 = own right (−x). */
export type FaceSide = 1 | -1;

/** The top of the nose bridge between the eyes (MediaPipe 168); not an eq. 5 point, but the nose's top. */
export const NOSE_TOP = 168;

export type LandmarkAnchor =
  /** On a lid edge, `along` steps of 8 from the inner corner (0) to the outer corner (8). */
  | { readonly part: 'lid'; readonly side: FaceSide; readonly lid: 'upper' | 'lower'; readonly along: number }
  /** On a brow's upper edge, `along` from its inner end (0) to its outer end (1). */
  | { readonly part: 'brow'; readonly side: FaceSide; readonly along: number }
  | { readonly part: 'nose'; readonly at: 'bottom' | 'wing'; readonly side?: FaceSide }
  | { readonly part: 'bridge' }
  /** On the centre line of a lip (`edge` outer or inner), or a mouth corner. */
  | { readonly part: 'lip'; readonly lip: 'upper' | 'lower'; readonly edge: 'outer' | 'inner' }
  | { readonly part: 'mouthCorner'; readonly side: FaceSide };

/** Group name → MediaPipe indices, the same sets (and order) as features/landmarks.ts. */
export const STYLISED_LANDMARK_GROUPS = {
  rightEyeContour: human.RIGHT_EYE_CONTOUR,
  leftEyeContour: human.LEFT_EYE_CONTOUR,
  rightBrowTop: human.RIGHT_BROW_TOP,
  leftBrowTop: human.LEFT_BROW_TOP,
  rightUpperLid: human.RIGHT_UPPER_LID,
  rightLowerLid: human.RIGHT_LOWER_LID,
  leftUpperLid: human.LEFT_UPPER_LID,
  leftLowerLid: human.LEFT_LOWER_LID,
  noseTop: [NOSE_TOP],
  noseBottom: [human.FeatureLandmark.noseBottom],
  noseWingRight: [human.FeatureLandmark.noseWingRight],
  noseWingLeft: [human.FeatureLandmark.noseWingLeft],
  upperLipTop: [human.FeatureLandmark.upperLipTop],
  upperLipInner: [human.FeatureLandmark.upperLipInner],
  lowerLipInner: [human.FeatureLandmark.lowerLipInner],
  lowerLipBottom: [human.FeatureLandmark.lowerLipBottom],
  mouthCornerRight: [human.FeatureLandmark.mouthCornerRight],
  mouthCornerLeft: [human.FeatureLandmark.mouthCornerLeft],
} as const satisfies Readonly<Record<string, readonly number[]>>;

export type StylisedLandmarkGroup = keyof typeof STYLISED_LANDMARK_GROUPS;

/**
 * A lid contour as features/landmarks.ts orders it: outer corner, lower lid outer→inner (7), inner
 * corner, upper lid inner→outer (7). The corners are taken from the upper lid, where both lids meet.
 */
function contourAnchors(contour: readonly number[], side: FaceSide): [number, LandmarkAnchor][] {
  return contour.map((mp, i): [number, LandmarkAnchor] => {
    if (i === 0) return [mp, { part: 'lid', side, lid: 'upper', along: 8 }];
    if (i < 8) return [mp, { part: 'lid', side, lid: 'lower', along: 8 - i }];
    return [mp, { part: 'lid', side, lid: 'upper', along: i - 8 }];
  });
}

/** Brow tops run outer → inner in features/landmarks.ts (e.g. 63, 105, 66). */
function browAnchors(top: readonly number[], side: FaceSide): [number, LandmarkAnchor][] {
  return top.map((mp, i): [number, LandmarkAnchor] => [mp, { part: 'brow', side, along: 0.75 - 0.25 * i }]);
}

/** Every landmark point, by MediaPipe index, with where it sits on a stylised face. */
export const STYLISED_LANDMARK_ANCHORS: ReadonlyMap<number, LandmarkAnchor> = new Map<number, LandmarkAnchor>([
  ...contourAnchors(human.RIGHT_EYE_CONTOUR, -1),
  ...contourAnchors(human.LEFT_EYE_CONTOUR, 1),
  ...browAnchors(human.RIGHT_BROW_TOP, -1),
  ...browAnchors(human.LEFT_BROW_TOP, 1),
  [NOSE_TOP, { part: 'bridge' }],
  [human.FeatureLandmark.noseBottom, { part: 'nose', at: 'bottom' }],
  [human.FeatureLandmark.noseWingRight, { part: 'nose', at: 'wing', side: -1 }],
  [human.FeatureLandmark.noseWingLeft, { part: 'nose', at: 'wing', side: 1 }],
  [human.FeatureLandmark.upperLipTop, { part: 'lip', lip: 'upper', edge: 'outer' }],
  [human.FeatureLandmark.upperLipInner, { part: 'lip', lip: 'upper', edge: 'inner' }],
  [human.FeatureLandmark.lowerLipInner, { part: 'lip', lip: 'lower', edge: 'inner' }],
  [human.FeatureLandmark.lowerLipBottom, { part: 'lip', lip: 'lower', edge: 'outer' }],
  [human.FeatureLandmark.mouthCornerRight, { part: 'mouthCorner', side: -1 }],
  [human.FeatureLandmark.mouthCornerLeft, { part: 'mouthCorner', side: 1 }],
]);

/** The MediaPipe indices of every stylised landmark, ascending (the order landmark arrays use). */
export const STYLISED_LANDMARK_INDICES: readonly number[] = [...STYLISED_LANDMARK_ANCHORS.keys()].sort((a, b) => a - b);
