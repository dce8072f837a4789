"""MediaPipe's canonical face topology (468 vertices, 898 triangles), as the face model uses it.

The canonical mesh is read from ``public/models/canonical_face_mesh.json`` (written by
``common.canonical_mesh`` during ``npm run setup``) or, when only the bundle is
there, straight out of ``public/models/face_landmarker.task``. Positions are in centimetres,
x towards the performer's left (image right), y up, z out of the face (towards the camera).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from common.canonical_mesh import read_canonical_mesh

ROOT = Path(__file__).resolve().parents[2]
MESH_JSON = ROOT / "public" / "models" / "canonical_face_mesh.json"
BUNDLE = ROOT / "public" / "models" / "face_landmarker.task"

VERTEX_COUNT = 468
TRIANGLE_COUNT = 898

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
        mesh = read_canonical_mesh(BUNDLE)
        positions = np.asarray(mesh.positions_cm, dtype=np.float64).reshape(-1, 3)
        triangles = np.asarray(mesh.triangles, dtype=np.int32).reshape(-1, 3)
    else:
        raise TopologyMissing(
            f"{json_path} is absent: run `npm run setup` (or `python -m common.canonical_mesh "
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
