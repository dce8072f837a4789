/**
 * FaceLandmarker index sets used by the features; identical to recognition/features/landmarks.py.
 * "Left"/"right" are the performer's sides (the performer's right eye is image-left, unmirrored).
 */

/** Fewest landmarks the features accept: the 468 mesh points (iris points are unused). */
export const MIN_LANDMARKS = 468;

// Full lid contours rather than the iris: the iris follows gaze, the contour mean stays put.
/** Performer's right eye lid contour; its mean is the eye centre CR. */
export const RIGHT_EYE_CONTOUR = [33, 7, 163, 144, 145, 153, 154, 155, 133, 173, 157, 158, 159, 160, 161, 246] as const;
/** Performer's left eye lid contour; its mean is the eye centre CL. */
export const LEFT_EYE_CONTOUR = [263, 249, 390, 373, 374, 380, 381, 382, 362, 398, 384, 385, 386, 387, 388, 466] as const;

/** Middle three points of each brow's upper arch ("top of the eyebrow" without the noisy ends). */
export const RIGHT_BROW_TOP = [63, 105, 66] as const;
/** See RIGHT_BROW_TOP. */
export const LEFT_BROW_TOP = [293, 334, 296] as const;

/** Three points per lid around the apex, averaged against jitter. */
export const RIGHT_UPPER_LID = [158, 159, 160] as const;
/** See RIGHT_UPPER_LID. */
export const RIGHT_LOWER_LID = [153, 145, 144] as const;
/** See RIGHT_UPPER_LID. */
export const LEFT_UPPER_LID = [385, 386, 387] as const;
/** See RIGHT_UPPER_LID. */
export const LEFT_LOWER_LID = [380, 374, 373] as const;

/** Single landmarks used by the eq. 5 measurements. */
export const FeatureLandmark = {
  noseBottom: 2,
  noseWingRight: 129,
  noseWingLeft: 358,
  upperLipTop: 0,
  lowerLipBottom: 17,
  upperLipInner: 13,
  lowerLipInner: 14,
  mouthCornerRight: 61,
  mouthCornerLeft: 291,
} as const;
