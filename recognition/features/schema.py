"""The versioned feature schema: named blocks, their sizes and their order in a full vector.

A trained model records FEATURE_SCHEMA_VERSION and the block names it used (and, for `hog` /
`lbp`, the selected region indices), so inference can rebuild exactly its input.
Bump the version whenever any definition in this package changes a value.
"""

from __future__ import annotations

from dataclasses import dataclass

from .appearance import HOG_SIZE, LBP_SIZE
from .geometry import EQ5_NAMES, MESH_NAMES

# A new block (cnn) is additive: no existing block's values or order change, so v1 models and
# recordings read exactly as before; the version stays.
FEATURE_SCHEMA_VERSION = 1
#: Size of the `cnn` block: face-api FaceExpressionNet's pooled last-conv embedding (the 256 values
#: its FC layer reads; ONNX output `features` of models/canonical/face_expression.onnx).
CNN_FEATURE_SIZE = 256
#: Number of blendshape scores (web/src/geometry/blendshapes.ts order).
BLENDSHAPE_COUNT = 52


@dataclass(frozen=True)
class FeatureBlock:
    """One named block: `size` values; `kind` says what it is computed from."""

    name: str
    size: int
    kind: str  # "landmarks" | "blendshapes" | "crop" | "cnn" (the canonical network, not extract_features)


#: All blocks, in the order a full feature vector concatenates them.
FEATURE_BLOCKS: tuple[FeatureBlock, ...] = (
    FeatureBlock("eq5", len(EQ5_NAMES), "landmarks"),
    FeatureBlock("mesh", len(MESH_NAMES), "landmarks"),
    FeatureBlock("blendshapes", BLENDSHAPE_COUNT, "blendshapes"),
    FeatureBlock("hog", HOG_SIZE, "crop"),
    FeatureBlock("lbp", LBP_SIZE, "crop"),
    FeatureBlock("cnn", CNN_FEATURE_SIZE, "cnn"),
)
BLOCK_NAMES = tuple(b.name for b in FEATURE_BLOCKS)
#: The blocks computed from the face itself (landmarks, blendshapes, crop): every block but `cnn`.
HANDCRAFTED_BLOCK_NAMES = tuple(b.name for b in FEATURE_BLOCKS if b.kind != "cnn")


def block_size(name: str) -> int:
    """Number of values in the block `name` (KeyError for an unknown name)."""
    for b in FEATURE_BLOCKS:
        if b.name == name:
            return b.size
    raise KeyError(name)


def schema_json() -> dict:
    """The schema as plain JSON (written into the shared vectors so the TS port checks its own)."""
    return {
        "version": FEATURE_SCHEMA_VERSION,
        "blocks": [{"name": b.name, "size": b.size, "kind": b.kind} for b in FEATURE_BLOCKS],
        "eq5_names": list(EQ5_NAMES),
        "mesh_names": list(MESH_NAMES),
    }
