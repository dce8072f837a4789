"""Blendweights for expression meshes that come without them (seed 003, step 1006).

1. Remove rigid head motion: align each expression mesh to its identity's neutral with a weighted
   Kabsch/Procrustes fit on the vertices that expressions barely move (forehead, nose bridge,
   temples) — the source document's "stabilised" meshes. Only on MediaPipe's 468-vertex topology,
   where those vertices are known; other topologies are taken as already stabilised.
2. Least squares: find b minimising ‖(mesh − neutral) − Σ_k b_k Δ_k‖² over a delta basis Δ (52, V, 3),
   bounded to [lower, upper] (default [0, 1], MediaPipe's range) with scipy's bounded solver,
   or unbounded with ``bounds=None``.

The basis comes from the dataset itself (``basis_for``): the linear blendshape model fitted to the
rows that do have blendweights, or — when none has — the mean key shapes of rows whose expression is
named after one of the 52 blendshapes (those rows get a one-hot weight of 1).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import lsq_linear

from common.blendshapes import BLENDSHAPE_COUNT, BLENDSHAPE_INDEX, NEUTRAL_INDEX

# Vertices (MediaPipe indices) that no expression moves much: the rigid-alignment anchors.
STABLE_VERTICES = [10, 338, 297, 332, 109, 67, 103, 151, 9, 8, 168, 6, 197, 195, 5, 234, 454, 127, 356,
                   162, 389, 21, 251, 54, 284]


def rigid_align(source: np.ndarray, target: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
    """``source`` (V, 3) moved by the rotation + translation that best fits it onto ``target``."""
    w = np.ones(len(source)) if weights is None else np.asarray(weights, dtype=np.float64)
    w = w / w.sum()
    cs, ct = w @ source, w @ target
    h = ((source - cs) * w[:, None]).T @ (target - ct)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return (source - cs) @ r.T + ct


def stable_weights(n_vertices: int) -> np.ndarray | None:
    if n_vertices != 468:
        return None  # another topology: no known stable vertices, so no alignment
    w = np.full(n_vertices, 1e-3)
    w[STABLE_VERTICES] = 1.0
    return w


def solve_blendweights(deltas: np.ndarray, basis: np.ndarray, bounds: tuple[float, float] | None = (0.0, 1.0),
                       active: np.ndarray | None = None) -> np.ndarray:
    """Least-squares blendweights: ``deltas`` (N, V, 3) or (V, 3), ``basis`` (K, V, 3) → (N, K) or (K,).

    ``active`` (K,) bool restricts the solve to some shapes (the others get 0); shapes whose basis is
    all zero are inactive anyway.
    """
    single = deltas.ndim == 2
    d = deltas.reshape(1 if single else deltas.shape[0], -1)
    a_full = basis.reshape(basis.shape[0], -1).T  # (3V, K)
    act = np.linalg.norm(a_full, axis=0) > 0
    if active is not None:
        act &= np.asarray(active, dtype=bool)
    a = a_full[:, act]
    out = np.zeros((d.shape[0], basis.shape[0]))
    if a.shape[1]:
        for i, row in enumerate(d):
            if bounds is None:
                out[i, act] = np.linalg.lstsq(a, row, rcond=None)[0]
            else:
                out[i, act] = lsq_linear(a, row, bounds=bounds, method="bvls").x
    return out[0] if single else out


def basis_for(data) -> np.ndarray:
    """A (52, V, 3) delta basis for ``data`` (see the module docstring); sets one-hot key-shape weights."""
    from .linear import LinearBlendshapeModel

    known = ~np.isnan(data.weights).any(axis=1)
    if known.any():
        return LinearBlendshapeModel.fit_data(data).deltas
    basis = np.zeros((BLENDSHAPE_COUNT,) + data.meshes.shape[1:])
    counts = np.zeros(BLENDSHAPE_COUNT)
    for r, name in enumerate(data.expression_names):
        k = BLENDSHAPE_INDEX.get(name)
        if k is None or k == NEUTRAL_INDEX:
            continue
        basis[k] += data.meshes[r] - data.neutrals[data.identity[r]]
        counts[k] += 1
        data.weights[r] = 0.0
        data.weights[r, k] = 1.0
    if not counts.any():
        raise ValueError("no row has blendweights and no expression is named after a blendshape "
                         "(e.g. 'jawOpen'): there is nothing to solve blendweights against")
    return basis / np.maximum(counts, 1)[:, None, None]


def fill_missing_blendweights(data, stabilise: bool = True, bounds=(0.0, 1.0)) -> int:
    """Solve blendweights in place for the rows of ``data`` that have none; returns how many were solved."""
    basis = basis_for(data)
    missing = np.flatnonzero(np.isnan(data.weights).any(axis=1))
    sw = stable_weights(data.meshes.shape[1])
    for r in missing:
        neutral = data.neutrals[data.identity[r]]
        mesh = rigid_align(data.meshes[r], neutral, sw) if stabilise and sw is not None else data.meshes[r]
        data.meshes[r] = mesh
        data.weights[r] = solve_blendweights(mesh - neutral, basis, bounds)
    return int(len(missing))
