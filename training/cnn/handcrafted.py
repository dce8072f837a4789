"""The r-CNN's handcrafted path input: recognition.features blocks of the 100 x 100 crop, and PCA.

Only blocks computed from the crop alone are used (HoG, LBP), so any dataset works: FER2013 and
image folders come without landmarks. Images of another input size are resized to 100 x 100 first,
as the features are defined on the normalised crop.
"""

from __future__ import annotations

import numpy as np

from .config import CNNConfig

_BLOCKS = ("hog", "lbp")


def handcrafted_dim(cfg: CNNConfig) -> int:
    from recognition.features import block_size

    for b in cfg.handcrafted_blocks:
        if b not in _BLOCKS:
            raise ValueError(f"handcrafted block {b!r} needs landmarks or blendshapes; use {_BLOCKS}")
    return sum(block_size(b) for b in cfg.handcrafted_blocks)


def handcrafted_features(images: np.ndarray, cfg: CNNConfig) -> np.ndarray:
    """(N, D) float32 handcrafted features of (N, S, S) uint8 crops."""
    import cv2

    from recognition.features import hog_features, lbp_features

    fns = {"hog": hog_features, "lbp": lbp_features}
    handcrafted_dim(cfg)
    out = np.empty((len(images), handcrafted_dim(cfg)), dtype=np.float32)
    for i, img in enumerate(images):
        if img.shape != (100, 100):
            img = cv2.resize(img, (100, 100), interpolation=cv2.INTER_AREA)
        out[i] = np.concatenate([fns[b](img) for b in cfg.handcrafted_blocks])
    return out


def fit_pca(features: np.ndarray, dim: int, eps: float = 1e-6) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean (D,), whitened components (D, dim) and explained-variance ratios (dim,) of (N, D) features.

    z = (f - mean) @ components has unit variance per component on the fitting data.
    """
    x = np.asarray(features, dtype=np.float64)
    mean = x.mean(axis=0)
    xc = x - mean
    _, s, vt = np.linalg.svd(xc, full_matrices=False)
    k = min(dim, vt.shape[0])
    var = s**2 / max(len(x) - 1, 1)
    comps = np.zeros((x.shape[1], dim))
    comps[:, :k] = vt[:k].T / np.sqrt(var[:k] + eps)[None, :]
    ratio = np.zeros(dim)
    ratio[:k] = var[:k] / max(var.sum(), eps)
    return mean.astype(np.float32), comps.astype(np.float32), ratio
