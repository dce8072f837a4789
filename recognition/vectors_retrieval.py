"""Writes tests/vectors/retrieval.v1.json: the shared reference of DeepExpr's retrieval distance and
score (recognition/retrieval/metrics.py; web/src/rig/retrieval.test.ts checks the TypeScript port).

Run ``python -m recognition.vectors_retrieval`` from the repo root (``--check`` only compares).
Inputs are rounded to 9 significant digits before use and outputs when written.

Layout: {format, version, generator, tolerance: {abs, rel}, cases: [{name, query: {features, eq5,
neutral}, database: [{features, eq5, neutral, relevant}], expect: {distributionQuery, js: [N],
relativeQuery, geometric: [N], runs: [{alpha, beta, distances: [N], score}]}}], canonicalDistributions:
[{name, labels, posterior, expect: [7]}]} (the app's expression as a distribution over the seven
canonical expressions: metrics.canonical_distribution).
Match: |actual − expected| ≤ abs + rel·|expected|.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from .retrieval.metrics import canonical_distribution, deepexpr_distances, expression_distribution, geometric_distances, geometry_scale, js_distance, normalised_rank, relative_geometry, scaled_geometry
from .vectors_file import render, vectors_main

FORMAT = "mimic.retrieval-vectors"
VERSION = 1
GENERATOR = "python -m recognition.vectors_retrieval"
OUTPUT = Path(__file__).resolve().parent.parent / "tests" / "vectors" / "retrieval.v1.json"
TOLERANCE = {"abs": 1e-9, "rel": 1e-7}
WEIGHTS = [(1.0, 0.0), (0.0, 1.0), (0.7, 0.3), (0.5, 0.5)]


def r9(v: float) -> float:
    return float(f"{v:.9g}")


def _vec(rng: np.random.Generator, n: int, scale: float = 1.0, floor: float | None = None) -> list[float]:
    v = rng.normal(0, scale, n)
    if floor is not None:
        v = np.abs(v) + floor
    return [r9(float(x)) for x in v]


def _expect(query: dict[str, Any], database: list[dict[str, Any]]) -> dict[str, Any]:
    """What the reference computes for one query against its database."""
    qp = expression_distribution(query["features"])
    qg = relative_geometry(query["eq5"], query["neutral"])
    dp = np.array([expression_distribution(e["features"]) for e in database])
    dg = np.array([relative_geometry(e["eq5"], e["neutral"]) for e in database])
    relevant = [e["relevant"] for e in database]
    runs = []
    for alpha, beta in WEIGHTS:
        d = deepexpr_distances(qp, qg, dp, dg, alpha, beta)
        runs.append({"alpha": alpha, "beta": beta, "distances": [r9(x) for x in d], "score": r9(normalised_rank(d, relevant))})
    return {
        "distributionQuery": [r9(x) for x in qp],
        "js": [r9(js_distance(qp, row)) for row in dp],
        "relativeQuery": [r9(x) for x in qg],
        "geometric": [r9(x) for x in geometric_distances(qg, dg)],
        "geometryScale": [r9(x) for x in geometry_scale(dg)],
        "scaledGeometric": [r9(x) for x in geometric_distances(scaled_geometry(qg, geometry_scale(dg)), scaled_geometry(dg, geometry_scale(dg)))],
        "runs": runs,
    }


def _case(name: str, seed: int, n: int, k: int = 16, m: int = 10, ties: bool = False, zero_neutral: bool = False) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    query = {"features": _vec(rng, k), "eq5": _vec(rng, m, 5, 2), "neutral": _vec(rng, m, 5, 2)}
    if zero_neutral:
        query["neutral"][0] = 0.0  # a closed mouth's height: must not divide by zero
    database: list[dict[str, Any]] = []
    for i in range(n):
        entry = {"features": _vec(rng, k), "eq5": _vec(rng, m, 5, 2), "neutral": query["neutral"] if i % 3 == 0 else _vec(rng, m, 5, 2)}
        if ties and i % 4 == 1:
            entry = {k_: v for k_, v in database[-1].items() if k_ != "relevant"}  # a duplicate: database order decides
        database.append({**entry, "relevant": bool(i % 2 == 0)})
    return {"name": name, "query": query, "database": database, "expect": _expect(query, database)}


#: The app's expression (labels, posterior) -> canonical distribution (metrics.canonical_distribution).
_EXPRESSIONS = [
    ("the canonical network's seven", ["neutral", "anger", "disgust", "fear", "joy", "sadness", "surprise"], [0.05, 0.1, 0.05, 0.1, 0.5, 0.1, 0.1]),
    ("a calibration set in its own order", ["joy", "surprise", "anger", "sadness", "disgust", "fear", "neutral"], [0.6, 0.1, 0.05, 0.05, 0.05, 0.05, 0.1]),
    ("synonyms and case add up", ["Neutral", "happy", "Joy", "angry"], [0.2, 0.3, 0.1, 0.4]),
    ("custom labels are left out (smile names joy)", ["neutral", "wink", "smile", "mouth left"], [0.2, 0.5, 0.2, 0.1]),
    ("no canonical label", ["wink", "mouth left"], [0.7, 0.3]),
]


def build_vectors() -> dict[str, Any]:
    cases = [
        _case("small database", 1, 6),
        _case("forty entries", 2, 40),
        _case("duplicate entries tie", 3, 12, ties=True),
        _case("a closed mouth's neutral is zero", 4, 8, m=3, zero_neutral=True),
    ]
    expressions = [{"name": n, "labels": labels, "posterior": post, "expect": [r9(x) for x in canonical_distribution(labels, post)]}
                   for n, labels, post in _EXPRESSIONS]
    return {"format": FORMAT, "version": VERSION, "generator": GENERATOR, "tolerance": TOLERANCE, "cases": cases,
            "canonicalDistributions": expressions}


def main(argv: list[str] | None = None) -> int:
    return vectors_main(argv, generator=GENERATOR, output=OUTPUT, build=build_vectors, description=__doc__.split("\n")[0])


if __name__ == "__main__":
    sys.exit(main())
