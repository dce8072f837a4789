"""MediaPipe's 52 blendshape names in its output order, read from ``common/blendshapes.json``.

The JSON file is the one list: web/src/geometry/blendshapes.ts imports it too. Names follow ARKit's
(MediaPipe adds ``_neutral``); "Left"/"Right" are the performer's own sides.
"""

from __future__ import annotations

import json
from pathlib import Path

BLENDSHAPE_NAMES: tuple[str, ...] = tuple(json.loads((Path(__file__).with_name("blendshapes.json")).read_text()))
BLENDSHAPE_COUNT = len(BLENDSHAPE_NAMES)
BLENDSHAPE_INDEX = {name: i for i, name in enumerate(BLENDSHAPE_NAMES)}
NEUTRAL_INDEX = BLENDSHAPE_INDEX["_neutral"]  # a detector score, not a shape
