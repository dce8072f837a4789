"""Face normalisation, seed 000 [0039]-[0041] eq. 1-4: undo roll, scale to a fixed inter-ocular distance.

Spaces:
- *normalised image* coordinates: MediaPipe's landmarks, x and y in [0, 1] of the image width and
  height, y down, z on the same scale as x.
- *image px*: x * width, y * height, z * width. Continuous coordinates: pixel (i, j) covers
  [i, i + 1) x [j, j + 1), so its centre is (i + 0.5, j + 0.5) (the canvas convention).
- *crop px*: the same continuous convention in the CROP_SIZE_PX x CROP_SIZE_PX face frame.

The similarity transform (eq. 1-4 as one matrix) is::

    s = D_BAR_PX / d,  d = |CL - CR|,  phi = atan2(CL.y - CR.y, CL.x - CR.x)
    crop = s * R(phi) @ (p - m) + EYES_MID_CROP_PX,  R(phi) = [[cos, sin], [-sin, cos]]   (eq. 1)

with CR / CL the performer's right / left eye centres (means of the lid contours), m their
midpoint. Roll is always removed in full (the seed's partial-rotation condition is not used: a
partial correction would break roll invariance). After it the eyes lie on the row
EYES_MID_CROP_PX[1], CR at x = 50 - D_BAR_PX / 2 and CL at x = 50 + D_BAR_PX / 2. z is scaled by s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from . import landmarks as lm

#: Side of the square face crop, px (seed [0058]: faces become 100 x 100).
CROP_SIZE_PX = 100
#: Inter-ocular distance (eye centre to eye centre) in the crop, px (the seed's d-bar). 36 px
#: keeps forehead top (~y 6) to chin (~y 96) of a neutral face inside the crop.
D_BAR_PX = 36.0
#: Where the midpoint between the eye centres lands in the crop, px (x, y).
EYES_MID_CROP_PX = (50.0, 32.0)
#: Below this inter-ocular distance in image px the face is treated as degenerate.
MIN_INTEROCULAR_PX = 1.0

FeatureErrorReason = Literal[
    "no_face", "too_few_landmarks", "non_finite", "bad_image_size", "degenerate_eyes", "bad_blendshapes", "bad_crop"
]


class FeatureError(ValueError):
    """Input from which no features can be computed; `reason` is one of FeatureErrorReason.

    The TypeScript port returns `{ ok: false, reason }` with the same reason strings instead of throwing.
    """

    def __init__(self, reason: FeatureErrorReason, detail: str = ""):
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason: FeatureErrorReason = reason


@dataclass(frozen=True)
class FaceFrame:
    """A face mapped into the normalised crop frame.

    Attributes:
        matrix_px_to_crop: (2, 3) float64 affine matrix taking image px to crop px (continuous
            convention, see module docstring); crop = M[:, :2] @ p + M[:, 2].
        landmarks_crop_px: (N, 3) float64 landmarks in crop px (z scaled like x and y).
        eye_right_px, eye_left_px: eye centres CR / CL in image px, shape (2,).
        roll_rad: in-plane rotation phi (positive = performer's left eye lower in the image).
        interocular_px: d, in image px.
    """

    matrix_px_to_crop: np.ndarray
    landmarks_crop_px: np.ndarray
    eye_right_px: np.ndarray
    eye_left_px: np.ndarray
    roll_rad: float
    interocular_px: float


def landmarks_to_px(landmarks_normalized, image_width_px: float, image_height_px: float) -> np.ndarray:
    """(N, 3) normalised-image landmarks to image px; raises FeatureError on unusable input."""
    if landmarks_normalized is None:
        raise FeatureError("no_face")
    if not (math.isfinite(image_width_px) and math.isfinite(image_height_px)) or image_width_px <= 0 or image_height_px <= 0:
        raise FeatureError("bad_image_size", f"{image_width_px} x {image_height_px}")
    pts = np.asarray(landmarks_normalized, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < lm.MIN_LANDMARKS:
        raise FeatureError("too_few_landmarks", f"shape {pts.shape}, need ({lm.MIN_LANDMARKS}+, 3)")
    if not np.all(np.isfinite(pts)):
        raise FeatureError("non_finite")
    return pts * np.array([image_width_px, image_height_px, image_width_px])


def eye_centres_px(points_px: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Performer's right and left eye centres (CR, CL): means of the lid contours, image px (x, y)."""
    right = points_px[list(lm.RIGHT_EYE_CONTOUR), :2].mean(axis=0)
    left = points_px[list(lm.LEFT_EYE_CONTOUR), :2].mean(axis=0)
    return right, left


def normalize_face(landmarks_normalized, image_width_px: float, image_height_px: float) -> FaceFrame:
    """Eq. 1-4: the similarity transform to the crop frame and the landmarks in it.

    Args:
        landmarks_normalized: (N >= 468, 3) MediaPipe landmarks in normalised image coordinates,
            or None when no face was found.
        image_width_px, image_height_px: size of the image the landmarks refer to.

    Raises:
        FeatureError: no_face, bad_image_size, too_few_landmarks, non_finite, degenerate_eyes.
    """
    pts = landmarks_to_px(landmarks_normalized, image_width_px, image_height_px)
    cr, cl = eye_centres_px(pts)
    dx, dy = float(cl[0] - cr[0]), float(cl[1] - cr[1])
    d = math.hypot(dx, dy)
    if not d >= MIN_INTEROCULAR_PX:
        raise FeatureError("degenerate_eyes", f"inter-ocular distance {d:.3g} px")
    roll = math.atan2(dy, dx)
    s = D_BAR_PX / d
    # s*cos(phi) and s*sin(phi) straight from the eye vector: no trig round trip.
    a, b = s * dx / d, s * dy / d
    mx, my = (cr[0] + cl[0]) / 2.0, (cr[1] + cl[1]) / 2.0
    tx = EYES_MID_CROP_PX[0] - (a * mx + b * my)
    ty = EYES_MID_CROP_PX[1] - (-b * mx + a * my)
    matrix = np.array([[a, b, tx], [-b, a, ty]], dtype=np.float64)
    out = np.empty_like(pts)
    out[:, 0] = a * pts[:, 0] + b * pts[:, 1] + tx
    out[:, 1] = -b * pts[:, 0] + a * pts[:, 1] + ty
    out[:, 2] = s * pts[:, 2]
    return FaceFrame(matrix, out, cr, cl, roll, d)
