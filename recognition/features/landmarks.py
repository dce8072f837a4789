"""MediaPipe FaceLandmarker index sets used by the features (478-point topology).

"Left"/"right" are the PERFORMER's sides (as in `web/src/geometry/landmarkGroups.ts`): in an
unmirrored camera image the performer's right eye is image-left (smaller x).
Mirrored in `web/src/features/landmarks.ts`; keep the two identical.
"""

from __future__ import annotations

#: Landmarks the features need at the very least: the 468 mesh points (the iris points are unused).
MIN_LANDMARKS = 468

# Full lid contours rather than the iris: the iris follows gaze, the contour mean stays put.
RIGHT_EYE_CONTOUR = (33, 7, 163, 144, 145, 153, 154, 155, 133, 173, 157, 158, 159, 160, 161, 246)
LEFT_EYE_CONTOUR = (263, 249, 390, 373, 374, 380, 381, 382, 362, 398, 384, 385, 386, 387, 388, 466)

# Middle three points of each brow's upper arch: "top of the eyebrow" without the noisy ends.
RIGHT_BROW_TOP = (63, 105, 66)
LEFT_BROW_TOP = (293, 334, 296)

# Three points per lid, centred on the lid apex, averaged against landmark jitter.
RIGHT_UPPER_LID = (158, 159, 160)
RIGHT_LOWER_LID = (153, 145, 144)
LEFT_UPPER_LID = (385, 386, 387)
LEFT_LOWER_LID = (380, 374, 373)

NOSE_BOTTOM = 2  # subnasale, just under the tip (1)
NOSE_WING_RIGHT = 129  # outermost alar points (widest pair measured on a real face)
NOSE_WING_LEFT = 358
UPPER_LIP_TOP = 0
LOWER_LIP_BOTTOM = 17
UPPER_LIP_INNER = 13
LOWER_LIP_INNER = 14
MOUTH_CORNER_RIGHT = 61
MOUTH_CORNER_LEFT = 291
