"""The linear blendshape baseline: mesh = neutral + Σ_k b_k · Δ_k, with one delta shape per blendweight.

The deltas are shared by all identities and fitted by (ridge-regularised) least squares to the
training rows: every expression mesh minus its identity's neutral, against its blendweights. This is
the "conventional linear blendshape model" the source document compares with, fitted to exactly the
rows the VAE trains on; given a held-out identity's neutral mesh it predicts that identity's
expressions by adding the deltas.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.blendshapes import NEUTRAL_INDEX


@dataclass
class LinearBlendshapeModel:
    deltas: np.ndarray  # (52, V, 3) centimetres

    @classmethod
    def fit(cls, neutrals: np.ndarray, identity: np.ndarray, weights: np.ndarray, meshes: np.ndarray,
            ridge: float = 1e-6) -> "LinearBlendshapeModel":
        known = ~np.isnan(weights).any(axis=1)
        if not known.any():
            raise ValueError("the linear baseline needs rows with blendweights")
        x = np.asarray(weights[known], dtype=np.float64).copy()
        x[:, NEUTRAL_INDEX] = 0.0  # `_neutral` has no shape
        y = (meshes[known] - neutrals[identity[known]]).reshape(int(known.sum()), -1)
        gram = x.T @ x + ridge * np.eye(x.shape[1])
        d = np.linalg.solve(gram, x.T @ y)
        return cls(d.reshape(x.shape[1], -1, 3))

    @classmethod
    def fit_data(cls, data, ridge: float = 1e-6) -> "LinearBlendshapeModel":
        return cls.fit(data.neutrals, data.identity, data.weights, data.meshes, ridge)

    def predict(self, neutrals: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """(B, V, 3) neutral meshes + (B, 52) blendweights → (B, V, 3)."""
        w = np.asarray(weights, dtype=np.float64).copy()
        w[:, NEUTRAL_INDEX] = 0.0
        return neutrals + np.einsum("bk,kvc->bvc", w, self.deltas)
