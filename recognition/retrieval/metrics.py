"""DeepExpr's retrieval distance and score (seed 001), the reference of web/src/rig/retrieval.ts.

- Expression features (a network's last hidden layer) become distributions (negatives clipped, sum
  1) and are compared by the Jensen–Shannon distance: sqrt of the JS divergence in bits, in [0, 1].
- Geometry: each side's eq. 5 measurements relative to its own neutral, (x − x_neutral) / x_neutral,
  so a character with a huge mouth and a human with a small one compare by how much each moved;
  each measurement is then divided by how much it varies over the character's database
  (``geometry_scale``: a diagonal Mahalanobis distance fitted on the database alone), so the lip
  heights, whose relative changes run ten times those of the brows, do not drown the other nine;
  the distance is the root mean square of the difference.
- φ = α · JS + β · geometric distance ÷ its largest value over the database for this query (so both
  terms lie in [0, 1] and α, β weigh like against like).
- Score of one query (DESIGN §7): the normalised average rank of the relevant entries,
  (Σ R_k − N_rel (N_rel + 1) / 2) ÷ (N · N_rel): 0 when every relevant entry comes first, near 1
  when they all come last. Ties in distance keep database order, in both languages.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from recognition.canonical.labels import CANONICAL_LABELS, canonical_name

EPS = 1e-12
# Below this a neutral measurement is treated as this (a closed mouth's height is ~0 px).
MIN_NEUTRAL = 1e-3


def expression_distribution(features: Sequence[float] | np.ndarray) -> np.ndarray:
    """A feature vector as a distribution: negatives clipped to 0, a tiny floor, sum 1."""
    p = np.clip(np.asarray(features, dtype=np.float64), 0.0, None) + EPS
    return p / p.sum()


def canonical_distribution(labels: Sequence[str], posterior: Sequence[float] | np.ndarray) -> np.ndarray:
    """The app's expression posterior (over a set's labels, or the network's) as a distribution over
    the seven canonical expressions in CANONICAL_LABELS order: each label's mass goes to its
    canonical name (two labels with one name add up); labels that name no canonical expression are
    left out and the rest renormalised. All zeros when no mass lands on a canonical expression."""
    p = np.asarray(posterior, dtype=np.float64)
    if p.shape != (len(labels),):
        raise ValueError(f"{p.shape[0] if p.ndim == 1 else p.shape} posterior values for {len(labels)} labels")
    out = np.zeros(len(CANONICAL_LABELS))
    for lab, v in zip(labels, p):
        c = canonical_name(lab)
        if c is not None and np.isfinite(v) and v > 0:
            out[CANONICAL_LABELS.index(c)] += v
    total = out.sum()
    return out / total if total > 0 else out


def js_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Jensen–Shannon distance (base 2) between two distributions of the same length, in [0, 1]."""
    p = np.asarray(p, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    if p.shape != q.shape:
        raise ValueError(f"distributions differ in length: {p.shape[0]} and {q.shape[0]}")
    m = 0.5 * (p + q)
    # 0 · log 0 = 0: only positive entries contribute.
    kl_pm = float(np.sum(np.where(p > 0, p * np.log2(np.where(p > 0, p, 1) / m), 0.0)))
    kl_qm = float(np.sum(np.where(q > 0, q * np.log2(np.where(q > 0, q, 1) / m), 0.0)))
    return float(np.sqrt(max(0.0, 0.5 * kl_pm + 0.5 * kl_qm)))


def relative_geometry(values: Sequence[float] | np.ndarray, neutral: Sequence[float] | np.ndarray) -> np.ndarray:
    """eq. 5 measurements relative to the same face's neutral ones: (x − n) / max(|n|, MIN_NEUTRAL)."""
    x = np.asarray(values, dtype=np.float64)
    n = np.asarray(neutral, dtype=np.float64)
    if x.shape != n.shape:
        raise ValueError(f"measurements and neutral differ in length: {x.shape[0]} and {n.shape[0]}")
    return (x - n) / np.maximum(np.abs(n), MIN_NEUTRAL)


# A measurement the database never moves counts as varying by 1 % (not 0: no division by zero).
MIN_GEOMETRY_SCALE = 1e-2


def geometry_scale(database_geometry: np.ndarray) -> np.ndarray:
    """Per measurement, its standard deviation over the database's relative geometry (N × m), at least MIN_GEOMETRY_SCALE."""
    g = np.asarray(database_geometry, dtype=np.float64)
    return np.maximum(g.std(axis=0), MIN_GEOMETRY_SCALE)


def scaled_geometry(geometry: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Relative geometry (m, or N × m) in units of the database's spread: what geometric_distances compares."""
    return np.asarray(geometry, dtype=np.float64) / np.asarray(scale, dtype=np.float64)


def geometric_distances(query: np.ndarray, database: np.ndarray) -> np.ndarray:
    """RMS difference between a query's relative geometry (m) and each database row's (N × m)."""
    d = np.asarray(database, dtype=np.float64) - np.asarray(query, dtype=np.float64)[None, :]
    return np.sqrt(np.mean(d * d, axis=1))


def deepexpr_distances(
    query_expression: np.ndarray,
    query_geometry: np.ndarray,
    database_expressions: np.ndarray,
    database_geometry: np.ndarray,
    alpha: float,
    beta: float,
) -> np.ndarray:
    """φ for every database entry: α · JS distance + β · geometric distance ÷ its largest over the database.

    Expressions are distributions (``expression_distribution``); geometry is relative
    (``relative_geometry``). α = 0 gives geometry-only retrieval, β = 0 expression-only.
    """
    out = np.zeros(len(database_expressions) if alpha else len(database_geometry))
    if beta:
        geo = geometric_distances(query_geometry, database_geometry)
        top = float(np.max(geo))
        if top > 0:
            out += beta * geo / top
    if alpha:
        out += alpha * np.array([js_distance(query_expression, row) for row in database_expressions])
    return out


def normalised_rank(distances: Sequence[float] | np.ndarray, relevant: Sequence[bool] | np.ndarray) -> float:
    """(Σ R_k − N_rel (N_rel + 1) / 2) ÷ (N · N_rel) over the relevant entries' ranks by distance."""
    d = np.asarray(distances, dtype=np.float64)
    rel = np.asarray(relevant, dtype=bool)
    if d.shape != rel.shape:
        raise ValueError(f"{d.shape[0]} distances but {rel.shape[0]} relevance flags")
    n_rel = int(rel.sum())
    if n_rel == 0:
        raise ValueError("no relevant entry: the score needs at least one (an expression the database lacks)")
    order = np.argsort(d, kind="stable")  # ties keep database order
    ranks = np.empty(len(d), dtype=np.int64)
    ranks[order] = np.arange(1, len(d) + 1)
    return float((ranks[rel].sum() - n_rel * (n_rel + 1) / 2) / (len(d) * n_rel))


def js_distances(query: np.ndarray, database: np.ndarray) -> np.ndarray:
    """``js_distance`` of one distribution against every row of a database (N × d), vectorised."""
    p = np.asarray(query, dtype=np.float64)[None, :]
    q = np.asarray(database, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != p.shape[1]:
        raise ValueError(f"the database's rows have {q.shape[-1]} values, the query {p.shape[1]}")
    m = 0.5 * (p + q)
    with np.errstate(divide="ignore", invalid="ignore"):
        kl_pm = np.sum(np.where(p > 0, p * np.log2(np.where(p > 0, p, 1) / m), 0.0), axis=1)
        kl_qm = np.sum(np.where(q > 0, q * np.log2(np.where(q > 0, q, 1) / m), 0.0), axis=1)
    return np.sqrt(np.maximum(0.0, 0.5 * kl_pm + 0.5 * kl_qm))
