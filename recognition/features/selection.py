"""Training-time region selection, seed 000 [0048]-[0051] eq. 6-8 (inference only applies the result).

Problem (eq. 6-8), T one-vs-rest tasks, n samples x_i in R^M, labels y_it in {-1, +1}:

    min_{W, b}  sum_t (1/n) sum_i log(1 + exp(-y_it (W[t] . x_i + b_t)))  +  lam * sum_j ||W[:, C_j]||_2

where C_j are the feature indices of group j (for HoG: one region's values, all tasks together).
Solved by FISTA (accelerated proximal gradient) with the fixed step 1/L,
L = ||[X, 1]||_2^2 / (4 n) (the logistic loss's Lipschitz bound); the prox of the l1,2 term is
group soft-thresholding. The biases are not penalised. Everything is deterministic: zero start,
fixed step, fixed iteration cap. Regions are kept where ||W[:, C_j]||_2 > group_norm_threshold.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .appearance import HOG_REGION_OFFSETS, HOG_REGION_SIZES, LBP_BINS, REGIONS


@dataclass(frozen=True)
class RegionSelection:
    """Result of select_groups: kept group indices (ascending), every group's norm, W (T, M), b (T,)."""

    selected: tuple[int, ...]
    group_norms: np.ndarray
    weights: np.ndarray
    biases: np.ndarray
    iterations: int


def hog_region_groups() -> list[np.ndarray]:
    """The `hog` block's indices, one group per region of REGIONS."""
    return [np.arange(o, o + s) for o, s in zip(HOG_REGION_OFFSETS, HOG_REGION_SIZES)]


def lbp_region_groups() -> list[np.ndarray]:
    """The `lbp` block's indices, one group per region of REGIONS (LBP_BINS values each)."""
    return [np.arange(r * LBP_BINS, (r + 1) * LBP_BINS) for r in range(len(REGIONS))]


def _loss_grad_at(X, Ysign, z):
    """Gradient of the loss at the margins z = X W^T + b (n, T)."""
    m = -Ysign * z
    # d/dz log(1 + exp(-y z)) = -y * sigmoid(-y z), computed without overflow.
    sig = np.where(m >= 0, 1.0 / (1.0 + np.exp(-np.abs(m))), np.exp(-np.abs(m)) / (1.0 + np.exp(-np.abs(m))))
    g = -Ysign * sig / X.shape[0]
    return g.T @ X, g.sum(axis=0)


def _group_index(groups, M):
    """(M,) group id of every feature (-1 outside every group) when the groups are disjoint, else None."""
    gid = np.full(M, -1, dtype=np.int64)
    if not len(groups):
        return gid
    idx = [np.asarray(g, dtype=np.int64).reshape(-1) for g in groups]
    flat = np.concatenate(idx)
    # Vectorised (a per-group loop cost more than a selection's FISTA step on 450 regions).
    if flat.size and (flat.min() < 0 or np.bincount(flat, minlength=M).max() > 1):
        return None
    gid[flat] = np.repeat(np.arange(len(idx)), [i.size for i in idx])
    return gid


def _group_norms(W, groups, gid):
    if gid is None:
        return np.array([np.sqrt(np.sum(W[:, idx] ** 2)) for idx in groups])
    inside = gid >= 0
    sq = np.einsum("tm,tm->m", W[:, inside], W[:, inside])
    return np.sqrt(np.bincount(gid[inside], weights=sq, minlength=len(groups)))


def _prox(W, groups, t, gid=None):
    """Group soft-thresholding with per-group thresholds t (scalar or (G,))."""
    t = np.broadcast_to(np.asarray(t, dtype=np.float64), (len(groups),))
    if gid is None:
        out = W.copy()
        for j, idx in enumerate(groups):
            norm = np.sqrt(np.sum(W[:, idx] ** 2))
            out[:, idx] = 0.0 if norm <= t[j] else W[:, idx] * (1.0 - t[j] / norm)
        return out
    norms = _group_norms(W, groups, gid)
    shrink = np.where(norms > t, 1.0 - t / np.where(norms > 0, norms, 1.0), 0.0)
    scale = np.ones(W.shape[1], dtype=W.dtype)
    inside = gid >= 0
    scale[inside] = shrink[gid[inside]]
    return W * scale


def group_scores_at_zero(X: np.ndarray, labels: np.ndarray, groups: Sequence[np.ndarray],
                         group_weights: Sequence[float] | None = None, dtype=np.float64) -> np.ndarray:
    """(G,) ||grad_{C_j} L(0, b*)||_2 / w_j: how strongly each group pulls away from zero, b* being
    the optimal biases alone (log-odds of each task's positives). Group j is non-zero at the optimum
    of eq. 6 only for lam below its score (strong-rule screening ranks groups by it). ``dtype`` as
    in select_groups (float32 spares a wide float32 block its float64 copy)."""
    X = np.asarray(X, dtype=dtype)
    Y = np.asarray(labels, dtype=np.float64)
    if Y.ndim == 1:
        Y = Y[:, None]
    Ysign = np.where(Y > 0, 1.0, -1.0)
    frac = np.clip(np.mean(Ysign > 0, axis=0), 1e-6, 1 - 1e-6)
    b = np.log(frac / (1 - frac))
    margins = np.broadcast_to(b, Ysign.shape).astype(dtype)  # W = 0: the margins are b
    gW, _ = _loss_grad_at(X, Ysign.astype(dtype), margins)
    w = np.ones(len(groups)) if group_weights is None else np.asarray(group_weights, dtype=np.float64)
    gid = _group_index(groups, X.shape[1])
    return _group_norms(gW, groups, gid) / w


def lambda_max(X: np.ndarray, labels: np.ndarray, groups: Sequence[np.ndarray],
               group_weights: Sequence[float] | None = None) -> float:
    """The smallest lam of eq. 6 at which every group is zero (the largest group score at zero)."""
    return float(np.max(group_scores_at_zero(X, labels, groups, group_weights))) if len(groups) else 0.0


def select_groups(X: np.ndarray, labels: np.ndarray, groups: Sequence[np.ndarray], lam: float = 0.05,
                  max_iter: int = 2000, tol: float = 1e-7, group_norm_threshold: float = 1e-4,
                  group_weights: Sequence[float] | None = None, dtype=np.float64) -> RegionSelection:
    """Eq. 6-8: multi-task l1,2-regularised logistic regression, groups kept by their norm.

    Args:
        X: (n, M) feature vectors (e.g. the `hog` block of n training crops).
        labels: (n, T) in {-1, +1} (or {0, 1}: 0 is read as -1), one column per expression.
        groups: the C_j, index arrays into the M features; need not cover every feature.
        lam: the weight of R(W) (eq. 6's lambda).
        tol: stop when max |W_k - W_{k-1}| falls below it.
        group_weights: optional w_j > 0 multiplying ||W[:, C_j]|| in R(W) (e.g. sqrt(|C_j|), so
            groups of different sizes compete fairly); None = all 1, exactly eq. 8.
        dtype: arithmetic precision (float32 halves the cost of ranking wide appearance blocks).
    """
    X = np.asarray(X, dtype=dtype)
    Y = np.asarray(labels, dtype=dtype)
    if Y.ndim == 1:
        Y = Y[:, None]
    Ysign = np.where(Y > 0, 1.0, -1.0).astype(dtype)
    n, M = X.shape
    T = Ysign.shape[1]
    # ||[X, 1]||_2^2 from the smaller Gram matrix (same value as the spectral norm, far cheaper than
    # an SVD), built without copying X next to a column of ones.
    if n <= M + 1:
        gram = (X @ X.T).astype(np.float64) + 1.0
    else:
        s = X.sum(axis=0, dtype=np.float64)
        gram = np.block([[(X.T @ X).astype(np.float64), s[:, None]], [s[None, :], np.array([[float(n)]])]])
    L = float(np.linalg.eigvalsh(gram)[-1]) / (4.0 * n)
    step = 1.0 / max(L, 1e-12)
    gw = np.ones(len(groups)) if group_weights is None else np.asarray(group_weights, dtype=np.float64)
    gw = gw.astype(dtype)
    gid = _group_index(groups, M)
    W = np.zeros((T, M), dtype=dtype)
    b = np.zeros(T, dtype=dtype)
    Wy, by, tk = W.copy(), b.copy(), 1.0
    it = 0
    keep, Xk = np.zeros(M, dtype=bool), X[:, :0]  # columns the margins read: all of Wy's non-zero ones
    for it in range(1, max_iter + 1):
        # Wy is group-sparse after the first step, so the margins need only its non-zero columns;
        # they are gathered again only when the support grows out of the last gathered set.
        live = np.any(Wy != 0, axis=0)
        if np.any(live & ~keep):
            keep = live if np.count_nonzero(live) < M // 2 else np.ones(M, dtype=bool)
            Xk = X if keep.all() else X[:, keep]
        gW, gb = _loss_grad_at(X, Ysign, Xk @ Wy[:, keep].T + by)
        W_new = _prox(Wy - dtype(step) * gW, groups, dtype(step * lam) * gw, gid)
        b_new = by - dtype(step) * gb
        t_new = (1.0 + np.sqrt(1.0 + 4.0 * tk * tk)) / 2.0
        mom = dtype((tk - 1.0) / t_new)
        Wy, by = W_new + mom * (W_new - W), b_new + mom * (b_new - b)
        # tol <= 0 asks for exactly max_iter steps: skip the convergence check's pass over W.
        delta = np.max(np.abs(W_new - W)) if M and tol > 0 else 0.0
        W, b, tk = W_new, b_new, t_new
        if tol > 0 and delta < tol:
            break
    norms = _group_norms(W, groups, gid)
    selected = tuple(int(j) for j in np.flatnonzero(norms > group_norm_threshold))
    return RegionSelection(selected, norms, W, b, it)


def apply_region_selection(block: np.ndarray, block_name: str, region_indices: Sequence[int]) -> np.ndarray:
    """The values of the chosen regions of a `hog` or `lbp` block, concatenated in the order given
    (what a model trained on a selection consumes; mirrors selectRegions in selection.ts)."""
    v = np.asarray(block)
    parts = []
    for r in region_indices:
        if not 0 <= r < len(REGIONS):
            raise IndexError(f"region {r} outside 0..{len(REGIONS) - 1}")
        if block_name == "hog":
            parts.append(v[HOG_REGION_OFFSETS[r]:HOG_REGION_OFFSETS[r] + HOG_REGION_SIZES[r]])
        elif block_name == "lbp":
            parts.append(v[r * LBP_BINS:(r + 1) * LBP_BINS])
        else:
            raise KeyError(f"regions apply to 'hog' and 'lbp', not {block_name!r}")
    return np.concatenate(parts) if parts else np.empty(0)
