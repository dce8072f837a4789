"""extract_features: every feature block of one face (mirrors web/src/features/extract.ts)."""

from __future__ import annotations

from typing import Iterable, Sequence

import numpy as np

from .appearance import hog_features, lbp_features
from .geometry import geometric_eq5, mesh_features
from .normalize import FaceFrame, FeatureError
from .schema import BLENDSHAPE_COUNT, BLOCK_NAMES


def extract_features(frame: FaceFrame, blendshapes: Sequence[float] | None = None, crop=None) -> dict[str, np.ndarray]:
    """The feature blocks of one face, by block name (float64 arrays).

    `eq5` and `mesh` always; `blendshapes` when scores are given (52, FaceLandmarker order);
    `hog` and `lbp` when the (100, 100) uint8 crop made with frame.matrix_px_to_crop is given.

    Raises:
        FeatureError: bad_blendshapes (wrong count or non-finite), bad_crop.
    """
    out = {"eq5": geometric_eq5(frame.landmarks_crop_px), "mesh": mesh_features(frame.landmarks_crop_px)}
    if blendshapes is not None:
        b = np.asarray(blendshapes, dtype=np.float64)
        if b.shape != (BLENDSHAPE_COUNT,) or not np.all(np.isfinite(b)):
            raise FeatureError("bad_blendshapes", f"need {BLENDSHAPE_COUNT} finite scores, got shape {b.shape}")
        out["blendshapes"] = b.copy()
    if crop is not None:
        out["hog"] = hog_features(crop)
        out["lbp"] = lbp_features(crop)
    return out


def concat_blocks(blocks: dict[str, np.ndarray], names: Iterable[str] = BLOCK_NAMES) -> np.ndarray:
    """The named blocks concatenated in the order given (KeyError when one was not computed)."""
    return np.concatenate([blocks[n] for n in names])
