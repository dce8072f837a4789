"""Feature extraction for the custom-expression recogniser (seed 000 [0038]-[0052]).

Pipeline: `normalize_face` (eq. 1-4) -> `make_crop` (OpenCV) -> `extract_features` (blocks `eq5`,
`mesh`, `blendshapes`, `hog`, `lbp`; see `schema`). `select_groups` is the training-time region
selection of eq. 6-8. The TypeScript port lives in web/src/features/ with the same names.
"""

from .appearance import REGIONS, hog_features, lbp_features
from .crop import make_crop, rgb_to_grey
from .extract import concat_blocks, extract_features
from .geometry import EQ5_NAMES, EQ5_STRICT_COUNT, MESH_NAMES, geometric_eq5, mesh_features
from .normalize import (CROP_SIZE_PX, D_BAR_PX, EYES_MID_CROP_PX, FaceFrame, FeatureError, normalize_face)
from .schema import BLOCK_NAMES, FEATURE_BLOCKS, FEATURE_SCHEMA_VERSION, block_size, schema_json
from .selection import RegionSelection, apply_region_selection, hog_region_groups, select_groups

__all__ = [
    "REGIONS", "hog_features", "lbp_features", "make_crop", "rgb_to_grey", "concat_blocks", "extract_features",
    "EQ5_NAMES", "EQ5_STRICT_COUNT", "MESH_NAMES", "geometric_eq5", "mesh_features", "CROP_SIZE_PX", "D_BAR_PX",
    "EYES_MID_CROP_PX", "FaceFrame", "FeatureError", "normalize_face", "BLOCK_NAMES", "FEATURE_BLOCKS",
    "FEATURE_SCHEMA_VERSION", "block_size", "schema_json", "RegionSelection", "apply_region_selection",
    "hog_region_groups", "select_groups",
]
