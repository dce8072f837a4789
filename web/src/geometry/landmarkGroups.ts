/**
 * Named groups of MediaPipe FaceLandmarker indices (478-point topology: 468 face points + 10 iris
 * points). "Left"/"right" are the performer's own sides: the performer's left eye appears on the
 * image's right in an unmirrored camera frame.
 */
export const LANDMARK_COUNT = 478;
export const FACE_MESH_VERTEX_COUNT = 468;

export const LandmarkIndex = {
  noseTip: 1,
  noseBridge: 6,
  chin: 152,
  foreheadTop: 10,
  /** Outermost cheek points, used for face width. */
  cheekRight: 234,
  cheekLeft: 454,
  upperLipInner: 13,
  lowerLipInner: 14,
  mouthCornerRight: 61,
  mouthCornerLeft: 291,
  rightEyeOuter: 33,
  rightEyeInner: 133,
  rightEyeUpper: 159,
  rightEyeLower: 145,
  leftEyeOuter: 263,
  leftEyeInner: 362,
  leftEyeUpper: 386,
  leftEyeLower: 374,
  /** Iris centres (only present in the 478-point output). */
  rightIris: 468,
  leftIris: 473,
} as const;

/** Brow arches, outer to inner. */
export const RIGHT_BROW = [70, 63, 105, 66, 107] as const;
export const LEFT_BROW = [300, 293, 334, 296, 336] as const;
