"""Seed 001 (DeepExpr): matching a human frame to character database entries by expression and geometry."""

from .metrics import (  # noqa: F401
    deepexpr_distances,
    expression_distribution,
    geometric_distances,
    js_distance,
    js_distances,
    normalised_rank,
    relative_geometry,
)
