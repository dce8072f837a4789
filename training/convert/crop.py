"""The face crop a canonical network is fed: the landmark box, padded to a square, resized.

face-api's FaceExpressionNet was trained on its detector's face boxes; in face-api the box is cut
out, padded with zeros (black) equally on both sides of the shorter dimension (padToSquare with
isCenterInputs) and resized to 112 x 112. We use the tight bounding box of the MediaPipe landmarks,
optionally scaled about its centre (face-api's own detector box is about 1.07x the landmark box).
"""

from __future__ import annotations

import numpy as np

FACEAPI_SIZE = 112
FACEAPI_BOX_SCALE = 1.07


def _js_round(x: float) -> int:
    """JavaScript's Math.round (halves up), not Python's round-half-to-even."""
    return int(np.floor(x + 0.5))


def landmark_box(landmarks_px: np.ndarray, scale: float = 1.0) -> tuple[float, float, float, float]:
    """(x0, y0, x1, y1) of the landmarks' tight bounding box, scaled about its centre."""
    pts = np.asarray(landmarks_px, dtype=np.float64)[:, :2]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * scale
    return float(c[0] - half[0]), float(c[1] - half[1]), float(c[0] + half[0]), float(c[1] + half[1])


def box_crop_square(rgb: np.ndarray, box: tuple[float, float, float, float], size: int = FACEAPI_SIZE) -> np.ndarray:
    """Cut `box` (rounded to whole pixels, clipped to the image), zero-pad it to a centred square, resize.

    Returns size x size x 3 uint8. Resizing is area-averaging (OpenCV INTER_AREA) when shrinking,
    bilinear when enlarging.
    """
    import cv2

    h, w = rgb.shape[:2]
    x0, y0 = max(0, int(round(box[0]))), max(0, int(round(box[1])))
    x1, y1 = min(w, int(round(box[2]))), min(h, int(round(box[3])))
    if x1 <= x0 or y1 <= y0:
        raise ValueError(f"empty face box {box} in a {w}x{h} image")
    face = rgb[y0:y1, x0:x1]
    fh, fw = face.shape[:2]
    side = max(fh, fw)
    square = np.zeros((side, side, 3), dtype=np.uint8)
    # face-api's padToSquare: round(diff / 2) after the image, the rest before it.
    before_y = (side - fh) - _js_round((side - fh) * 0.5)
    before_x = (side - fw) - _js_round((side - fw) * 0.5)
    square[before_y:before_y + fh, before_x:before_x + fw] = face
    interp = cv2.INTER_AREA if side > size else cv2.INTER_LINEAR
    return cv2.resize(square, (size, size), interpolation=interp)


# fer (FER2013 mini-Xception): fer crops its Haar-cascade box made square, plus 10 px on every
# side, from the grey image, and resizes to 64 x 64 (cv2.resize, bilinear). On the astronaut
# fixture frame that box is 1.08x the landmark box's width, centred horizontally, with its centre
# 0.405 of the landmark box's height below the box top (the Haar box sits higher than the
# landmark box, which reaches the chin). One face measured; a first approximation.
FER_SIZE = 64
FER_SIDE_PER_WIDTH = 1.08
FER_CENTRE_Y = 0.405


def fer_box(landmarks_px: np.ndarray) -> tuple[float, float, float, float]:
    """The square fer-style crop box (x0, y0, x1, y1) from MediaPipe landmarks in pixels."""
    x0, y0, x1, y1 = landmark_box(landmarks_px)
    side = FER_SIDE_PER_WIDTH * (x1 - x0)
    cx, cy = 0.5 * (x0 + x1), y0 + FER_CENTRE_Y * (y1 - y0)
    return cx - side / 2, cy - side / 2, cx + side / 2, cy + side / 2


def grey_crop(grey: np.ndarray, box: tuple[float, float, float, float], size: int = FER_SIZE) -> np.ndarray:
    """Cut `box` (whole pixels; outside the image replicates the border) and resize bilinearly."""
    import cv2

    x0, y0, x1, y1 = (int(round(v)) for v in box)
    h, w = grey.shape[:2]
    pad = max(0, -x0, -y0, x1 - w, y1 - h)
    src = cv2.copyMakeBorder(grey, pad, pad, pad, pad, cv2.BORDER_REPLICATE) if pad else grey
    face = src[y0 + pad:y1 + pad, x0 + pad:x1 + pad]
    return cv2.resize(face, (size, size), interpolation=cv2.INTER_LINEAR)
