"""MediaPipe's canonical face topology (468 vertices, 898 triangles) and the 52 blendshape names.

The canonical mesh is read from ``public/models/canonical_face_mesh.json`` (written by
``python -m server.assets.canonical_mesh`` during ``npm run setup``) or, when only the bundle is
there, straight out of ``public/models/face_landmarker.task``. Positions are in centimetres,
x towards the performer's left (image right), y up, z out of the face (towards the camera).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
MESH_JSON = ROOT / "public" / "models" / "canonical_face_mesh.json"
BUNDLE = ROOT / "public" / "models" / "face_landmarker.task"

VERTEX_COUNT = 468
TRIANGLE_COUNT = 898

# The 52 blendshape categories FaceLandmarker outputs, in its output order (a copy of
# web/src/geometry/blendshapes.ts). "Left"/"Right" are the performer's own sides.
BLENDSHAPE_NAMES: tuple[str, ...] = (
    "_neutral", "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight",
    "cheekPuff", "cheekSquintLeft", "cheekSquintRight", "eyeBlinkLeft", "eyeBlinkRight",
    "eyeLookDownLeft", "eyeLookDownRight", "eyeLookInLeft", "eyeLookInRight", "eyeLookOutLeft",
    "eyeLookOutRight", "eyeLookUpLeft", "eyeLookUpRight", "eyeSquintLeft", "eyeSquintRight",
    "eyeWideLeft", "eyeWideRight", "jawForward", "jawLeft", "jawOpen", "jawRight", "mouthClose",
    "mouthDimpleLeft", "mouthDimpleRight", "mouthFrownLeft", "mouthFrownRight", "mouthFunnel",
    "mouthLeft", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthPressLeft", "mouthPressRight",
    "mouthPucker", "mouthRight", "mouthRollLower", "mouthRollUpper", "mouthShrugLower",
    "mouthShrugUpper", "mouthSmileLeft", "mouthSmileRight", "mouthStretchLeft", "mouthStretchRight",
    "mouthUpperUpLeft", "mouthUpperUpRight", "noseSneerLeft", "noseSneerRight",
)
BLENDSHAPE_COUNT = len(BLENDSHAPE_NAMES)
BLENDSHAPE_INDEX = {name: i for i, name in enumerate(BLENDSHAPE_NAMES)}
NEUTRAL_INDEX = 0  # `_neutral` carries no geometry; the expression encoder ignores it

# Landmarks used for normalisation (MediaPipe face-mesh indices).
NOSE_TIP = 1  # the landmark put at the origin
NOSE_BRIDGE = 168  # between the eyes: |NOSE_TIP - NOSE_BRIDGE| is the "nose length" set to 1


class TopologyMissing(FileNotFoundError):
    """Neither the canonical mesh JSON nor the FaceLandmarker bundle is present."""


@dataclass(frozen=True)
class Topology:
    vertices: np.ndarray  # (468, 3) float64, centimetres
    triangles: np.ndarray  # (898, 3) int32

    @property
    def vertex_count(self) -> int:
        return int(self.vertices.shape[0])


@lru_cache(maxsize=4)
def load_topology(path: str | None = None) -> Topology:
    """The canonical mesh; raises TopologyMissing with the command that creates it."""
    json_path = Path(path) if path else MESH_JSON
    if json_path.is_file():
        doc = json.loads(json_path.read_text())
        positions = np.asarray(doc["positionsCm"], dtype=np.float64).reshape(-1, 3)
        triangles = np.asarray(doc["triangles"], dtype=np.int32).reshape(-1, 3)
    elif path is None and BUNDLE.is_file():
        from server.assets.canonical_mesh import read_canonical_mesh

        mesh = read_canonical_mesh(BUNDLE)
        positions = np.asarray(mesh.positions_cm, dtype=np.float64).reshape(-1, 3)
        triangles = np.asarray(mesh.triangles, dtype=np.int32).reshape(-1, 3)
    else:
        raise TopologyMissing(
            f"{json_path} is absent: run `npm run setup` (or `python -m server.assets.canonical_mesh "
            "public/models/face_landmarker.task public/models/canonical_face_mesh.json`)"
        )
    if positions.shape != (VERTEX_COUNT, 3) or triangles.shape != (TRIANGLE_COUNT, 3):
        raise ValueError(f"canonical mesh has {positions.shape[0]} vertices / {triangles.shape[0]} triangles, "
                         f"expected {VERTEX_COUNT} / {TRIANGLE_COUNT}")
    positions.setflags(write=False)
    triangles.setflags(write=False)
    return Topology(positions, triangles)


def adjacency(triangles: np.ndarray, n: int) -> list[np.ndarray]:
    """Vertex neighbours from a triangle list."""
    nbrs: list[set[int]] = [set() for _ in range(n)]
    for a, b, c in np.asarray(triangles):
        nbrs[a].update((b, c))
        nbrs[b].update((a, c))
        nbrs[c].update((a, b))
    return [np.fromiter(sorted(s), dtype=np.int64) for s in nbrs]
