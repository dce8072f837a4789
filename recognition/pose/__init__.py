"""Seed 002 section 4.2: head pose from a perspective-n-point solve on face landmarks.

`solve_pnp` (EPnP, then Levenberg–Marquardt on the reprojection error) is the reference for the
TypeScript port in web/src/rig/pnp.ts; both are pinned by tests/vectors/pnp.v1.json
(`python -m recognition.vectors_pnp`), which also holds OpenCV's solvePnP answers.
"""

from .pnp import (  # noqa: F401
    MIN_POINTS,
    MIN_POINTS_NON_PLANAR,
    PnpResult,
    head_angles_deg,
    rodrigues_to_rotation,
    rotation_from_head_angles,
    rotation_to_rodrigues,
    solve_epnp,
    solve_pnp,
)
