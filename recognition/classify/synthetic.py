"""Seeded synthetic clustered features standing in for real demonstrations (tests, bench, vectors)."""

from __future__ import annotations

import numpy as np

from .train import LabelledRecording

__all__ = ["cluster_centres", "demonstrations", "performance"]


def cluster_centres(n_labels: int, dim: int, seed: int, separation: float = 1.0) -> np.ndarray:
    """(L, d) label centres; row 0 (neutral) at the origin, the rest random with norm ``separation``·√d/2."""
    rng = np.random.default_rng(seed)
    c = rng.normal(size=(n_labels, dim))
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    c *= separation * np.sqrt(dim) / 2
    c[0] = 0.0
    return c


def demonstrations(
    centres: np.ndarray, labels: tuple[str, ...], frames: int, noise: float, seed: int
) -> list[LabelledRecording]:
    """One recording per label of ``frames`` frames around its centre (i.i.d. Gaussian noise)."""
    rng = np.random.default_rng(seed)
    return [
        LabelledRecording(c + noise * rng.normal(size=(frames, c.shape[0])), [lab] * frames)
        for c, lab in zip(centres, labels)
    ]


def performance(centres: np.ndarray, segments: list[tuple[int, int]], noise: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Frames for a scripted performance: ``segments`` is [(label index, frame count), ...].

    Returns (features (n, d), truth (n,))."""
    rng = np.random.default_rng(seed)
    truth = np.concatenate([np.full(n, li, dtype=np.int64) for li, n in segments])
    x = centres[truth] + noise * rng.normal(size=(truth.size, centres.shape[1]))
    return x, truth
