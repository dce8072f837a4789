"""The normalised grey face crop, made with OpenCV (the browser makes its own in crop.ts).

Pixel parity with the canvas crop is not expected (different resampling, and the canvas has no
replicate border); parity is checked on the matrix and on everything computed from a given crop.
"""

from __future__ import annotations

import numpy as np

from .normalize import CROP_SIZE_PX


def rgb_to_grey(rgb: np.ndarray) -> np.ndarray:
    """uint8 grey = round(0.299 R + 0.587 G + 0.114 B), the same formula as crop.ts."""
    f = np.asarray(rgb, dtype=np.float64)
    return np.clip(np.floor(f[..., 0] * 0.299 + f[..., 1] * 0.587 + f[..., 2] * 0.114 + 0.5), 0, 255).astype(np.uint8)


def make_crop(image: np.ndarray, matrix_px_to_crop: np.ndarray) -> np.ndarray:
    """(100, 100) uint8 grey crop of an RGB (H, W, 3) or grey (H, W) uint8 image.

    Bilinear, border replicate. The matrix uses continuous pixel coordinates (pixel centres at
    +0.5); OpenCV puts pixel centres at integers, so the matrix is conjugated by a half-pixel shift:
    t_cv = t + A (0.5, 0.5) - (0.5, 0.5).
    """
    import cv2  # imported here so that feature code without crops needs no OpenCV

    m = np.asarray(matrix_px_to_crop, dtype=np.float64).copy()
    m[:, 2] += m[:, :2] @ np.array([0.5, 0.5]) - 0.5
    warped = cv2.warpAffine(np.ascontiguousarray(image), m, (CROP_SIZE_PX, CROP_SIZE_PX),
                            flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return warped if warped.ndim == 2 else rgb_to_grey(warped)
