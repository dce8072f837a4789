"""Read MediaPipe's canonical face mesh out of the FaceLandmarker bundle.

The bundle (a zip) carries ``geometry_pipeline_metadata_landmarks.binarypb``, a serialised
``GeometryPipelineMetadata`` protobuf whose ``canonical_mesh`` holds the 468-vertex topology that
MediaPipe's own face geometry pipeline uses. Reading it from the bundle (rather than copying the
triangle list into the source tree) keeps the mesh in step with whatever bundle setup verified.

Only the protobuf wire format is needed, so this module decodes it directly instead of pulling in
the protobuf runtime and MediaPipe's .proto files.

    python -m common.canonical_mesh public/models/face_landmarker.task public/models/canonical_face_mesh.json
"""

from __future__ import annotations

import json
import struct
import sys
import zipfile
from dataclasses import dataclass
from pathlib import Path

METADATA_ENTRY = "geometry_pipeline_metadata_landmarks.binarypb"
FLOATS_PER_VERTEX = 5  # VERTEX_PT: x, y, z, u, v


class MeshFormatError(ValueError):
    """The bundle does not hold a canonical mesh in the expected layout."""


@dataclass(frozen=True)
class CanonicalMesh:
    """Canonical face topology: positions in centimetres (MediaPipe's metric space), texture coordinates, triangles."""

    positions_cm: list[float]  # x, y, z per vertex
    uvs: list[float]  # u, v per vertex
    triangles: list[int]  # three vertex indices per triangle

    @property
    def vertex_count(self) -> int:
        return len(self.positions_cm) // 3

    @property
    def triangle_count(self) -> int:
        return len(self.triangles) // 3


def _read_varint(data: bytes, pos: int) -> tuple[int, int]:
    result = 0
    shift = 0
    while True:
        if pos >= len(data):
            raise MeshFormatError("truncated varint in geometry metadata")
        byte = data[pos]
        pos += 1
        result |= (byte & 0x7F) << shift
        if not byte & 0x80:
            return result, pos
        shift += 7
        if shift > 63:
            raise MeshFormatError("varint longer than 64 bits in geometry metadata")


def _fields(data: bytes):
    """Yield (field_number, wire_type, value) for one protobuf message; value is int or bytes."""
    pos = 0
    while pos < len(data):
        key, pos = _read_varint(data, pos)
        field, wire = key >> 3, key & 7
        if wire == 0:
            value, pos = _read_varint(data, pos)
        elif wire == 1:
            value, pos = data[pos : pos + 8], pos + 8
        elif wire == 2:
            length, pos = _read_varint(data, pos)
            value, pos = data[pos : pos + length], pos + length
        elif wire == 5:
            value, pos = data[pos : pos + 4], pos + 4
        else:
            raise MeshFormatError(f"unsupported protobuf wire type {wire}")
        if pos > len(data):
            raise MeshFormatError("truncated field in geometry metadata")
        yield field, wire, value


def parse_geometry_metadata(blob: bytes) -> CanonicalMesh:
    """Decode GeometryPipelineMetadata → canonical_mesh (field 1) → vertex_buffer (3) / index_buffer (4)."""
    mesh_bytes = next((v for f, w, v in _fields(blob) if f == 1 and w == 2), None)
    if mesh_bytes is None:
        raise MeshFormatError("geometry metadata has no canonical_mesh")
    vertex_buffer: list[float] = []
    index_buffer: list[int] = []
    for field, wire, value in _fields(mesh_bytes):
        if field == 3 and wire == 2:  # packed floats
            vertex_buffer.extend(struct.unpack(f"<{len(value) // 4}f", value))
        elif field == 3 and wire == 5:
            vertex_buffer.append(struct.unpack("<f", value)[0])
        elif field == 4 and wire == 2:  # packed varints
            pos = 0
            while pos < len(value):
                idx, pos = _read_varint(value, pos)
                index_buffer.append(idx)
        elif field == 4 and wire == 0:
            index_buffer.append(value)
    if not vertex_buffer or len(vertex_buffer) % FLOATS_PER_VERTEX:
        raise MeshFormatError(f"vertex buffer of {len(vertex_buffer)} floats is not {FLOATS_PER_VERTEX} per vertex")
    if not index_buffer or len(index_buffer) % 3:
        raise MeshFormatError(f"index buffer of {len(index_buffer)} entries is not a triangle list")
    n = len(vertex_buffer) // FLOATS_PER_VERTEX
    if max(index_buffer) >= n:
        raise MeshFormatError("index buffer points past the vertex buffer")
    positions = [vertex_buffer[i * 5 + k] for i in range(n) for k in range(3)]
    uvs = [vertex_buffer[i * 5 + k] for i in range(n) for k in (3, 4)]
    return CanonicalMesh(positions, uvs, index_buffer)


def read_canonical_mesh(task_path: Path) -> CanonicalMesh:
    """Open the .task bundle and decode its canonical mesh."""
    try:
        with zipfile.ZipFile(task_path) as bundle:
            blob = bundle.read(METADATA_ENTRY)
    except KeyError as exc:
        raise MeshFormatError(f"{task_path} has no {METADATA_ENTRY}") from exc
    except zipfile.BadZipFile as exc:
        raise MeshFormatError(f"{task_path} is not a FaceLandmarker bundle (not a zip)") from exc
    return parse_geometry_metadata(blob)


def mesh_to_json(mesh: CanonicalMesh, source: str) -> dict:
    """The layout web/src/characters/mesh reads: flat arrays, counts stated for validation."""
    return {
        "format": "mimic.canonical-face-mesh",
        "version": 1,
        "source": source,
        "vertexCount": mesh.vertex_count,
        "triangleCount": mesh.triangle_count,
        "positionsCm": [round(v, 6) for v in mesh.positions_cm],
        "uvs": [round(v, 6) for v in mesh.uvs],
        "triangles": mesh.triangles,
    }


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print("usage: python -m common.canonical_mesh BUNDLE.task OUT.json", file=sys.stderr)
        return 2
    task, out = Path(argv[0]), Path(argv[1])
    mesh = read_canonical_mesh(task)
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(mesh_to_json(mesh, f"{task.name}:{METADATA_ENTRY}")))
    tmp.replace(out)
    print(f"canonical mesh: {mesh.vertex_count} vertices, {mesh.triangle_count} triangles → {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
