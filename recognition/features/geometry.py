"""Geometric feature blocks, computed on landmarks in crop px (see normalize.py).

Because the crop frame has already removed translation, scale and roll, every value here is
invariant to them; units are crop px (inter-ocular distance = D_BAR_PX) or radians.

Block `eq5` (seed 000 [0043]-[0044]): eq. 5 lists NINE measurements but [0043] defines TEN (it
also names nose width, which eq. 5 leaves out). The block holds eq. 5's nine in eq. 5's order, then
nose width as a tenth, so a model wanting the strict eq. 5 set takes the first nine.
"Vertical"/"horizontal" are crop-frame y/x (eyes horizontal); heights are positive in a normal face.
"""

from __future__ import annotations

import math

import numpy as np

from . import landmarks as lm
from .normalize import EYES_MID_CROP_PX

#: Names of the `eq5` block, in order; values in crop px.
EQ5_NAMES = (
    "left_eyebrow_height",  # eye centre y - mean y of the brow's top arch
    "right_eyebrow_height",
    "left_eyelid_height",  # mean lower-lid y - mean upper-lid y
    "right_eyelid_height",
    "nose_height",  # nose bottom (2) y - eye-midpoint y
    "upper_lip_height",  # mouth centre y - upper lip top (0) y
    "lower_lip_height",  # lower lip bottom (17) y - mouth centre y
    "left_mouth_corner_width",  # |corner 291 - mouth centre|
    "right_mouth_corner_width",  # |corner 61 - mouth centre|
    "nose_width",  # |x(358) - x(129)|; [0043] only, not in eq. 5
)
#: How many of EQ5_NAMES are eq. 5 proper.
EQ5_STRICT_COUNT = 9

#: Block `mesh`: (name, kind, a, b). kind "dist" = |p_b - p_a| (2-D), "dy" = y_b - y_a,
#: "dx" = x_b - x_a (crop px), "angle" = atan2(y_b - y_a, x_b - x_a) (rad). Signs are chosen so
#: that a neutral face gives positive dy values. Mirrored in web/src/features/geometry.ts.
MESH_MEASUREMENTS: tuple[tuple[str, str, int, int], ...] = (
    ("mouth_width", "dist", 61, 291),
    ("mouth_inner_width", "dist", 78, 308),
    ("mouth_open_inner", "dist", 13, 14),
    ("mouth_open_outer", "dist", 0, 17),
    ("mouth_open_inner_right", "dist", 82, 87),
    ("mouth_open_inner_left", "dist", 312, 317),
    ("upper_lip_thickness", "dist", 0, 13),
    ("lower_lip_thickness", "dist", 14, 17),
    ("mouth_corner_right_raise", "dy", 61, 14),  # grows as the corner lifts (smile)
    ("mouth_corner_left_raise", "dy", 291, 14),
    ("mouth_shift_x", "dx", 2, 13),  # mouth centre left/right of the nose bottom
    ("mouth_tilt", "angle", 61, 291),
    ("mouth_corner_right_to_eye", "dist", 33, 61),
    ("mouth_corner_left_to_eye", "dist", 263, 291),
    ("mouth_corner_right_to_chin", "dist", 61, 152),
    ("mouth_corner_left_to_chin", "dist", 291, 152),
    ("right_eye_open_inner", "dist", 158, 153),
    ("right_eye_open_mid", "dist", 159, 145),
    ("right_eye_open_outer", "dist", 160, 144),
    ("left_eye_open_inner", "dist", 385, 380),
    ("left_eye_open_mid", "dist", 386, 374),
    ("left_eye_open_outer", "dist", 387, 373),
    ("right_eye_width", "dist", 33, 133),
    ("left_eye_width", "dist", 362, 263),
    ("right_brow_inner_to_eye", "dy", 107, 133),
    ("left_brow_inner_to_eye", "dy", 336, 362),
    ("right_brow_outer_to_eye", "dy", 70, 33),
    ("left_brow_outer_to_eye", "dy", 300, 263),
    ("right_brow_mid_to_lid", "dy", 105, 159),
    ("left_brow_mid_to_lid", "dy", 334, 386),
    ("brow_inner_gap", "dist", 107, 336),
    ("brow_lower_inner_gap", "dist", 55, 285),
    ("right_cheek_to_lower_lid", "dy", 145, 50),  # shrinks as the cheek rises (squint, smile)
    ("left_cheek_to_lower_lid", "dy", 374, 280),
    ("nose_tip_to_upper_lip", "dy", 1, 0),
    ("nostril_width", "dist", 98, 327),
    ("chin_to_lower_lip", "dy", 17, 152),
    ("chin_to_nose_tip", "dy", 1, 152),
    ("jaw_width", "dist", 172, 397),
    ("face_width", "dist", 234, 454),
    ("face_height", "dist", 10, 152),
)
MESH_NAMES = tuple(m[0] for m in MESH_MEASUREMENTS)


def _mean_y(p: np.ndarray, idx) -> float:
    return float(np.mean(p[list(idx), 1]))


def geometric_eq5(landmarks_crop_px: np.ndarray) -> np.ndarray:
    """The `eq5` block (EQ5_NAMES, 10 values, crop px) from landmarks in crop px, shape (N, 2+)."""
    p = np.asarray(landmarks_crop_px, dtype=np.float64)
    right_eye_y = _mean_y(p, lm.RIGHT_EYE_CONTOUR)
    left_eye_y = _mean_y(p, lm.LEFT_EYE_CONTOUR)
    mouth_c = (p[lm.UPPER_LIP_INNER, :2] + p[lm.LOWER_LIP_INNER, :2]) / 2.0
    return np.array([
        left_eye_y - _mean_y(p, lm.LEFT_BROW_TOP),
        right_eye_y - _mean_y(p, lm.RIGHT_BROW_TOP),
        _mean_y(p, lm.LEFT_LOWER_LID) - _mean_y(p, lm.LEFT_UPPER_LID),
        _mean_y(p, lm.RIGHT_LOWER_LID) - _mean_y(p, lm.RIGHT_UPPER_LID),
        # The eye midpoint is pinned to EYES_MID_CROP_PX by construction.
        p[lm.NOSE_BOTTOM, 1] - EYES_MID_CROP_PX[1],
        mouth_c[1] - p[lm.UPPER_LIP_TOP, 1],
        p[lm.LOWER_LIP_BOTTOM, 1] - mouth_c[1],
        math.hypot(*(p[lm.MOUTH_CORNER_LEFT, :2] - mouth_c)),
        math.hypot(*(p[lm.MOUTH_CORNER_RIGHT, :2] - mouth_c)),
        abs(p[lm.NOSE_WING_LEFT, 0] - p[lm.NOSE_WING_RIGHT, 0]),
    ], dtype=np.float64)


def mesh_features(landmarks_crop_px: np.ndarray) -> np.ndarray:
    """The `mesh` block (MESH_NAMES, crop px or rad) from landmarks in crop px, shape (N, 2+)."""
    p = np.asarray(landmarks_crop_px, dtype=np.float64)
    out = np.empty(len(MESH_MEASUREMENTS), dtype=np.float64)
    for k, (_, kind, a, b) in enumerate(MESH_MEASUREMENTS):
        dx, dy = p[b, 0] - p[a, 0], p[b, 1] - p[a, 1]
        if kind == "dist":
            out[k] = math.hypot(dx, dy)
        elif kind == "dy":
            out[k] = dy
        elif kind == "dx":
            out[k] = dx
        else:
            out[k] = math.atan2(dy, dx)
    return out
