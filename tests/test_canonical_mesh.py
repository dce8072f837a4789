"""The canonical face mesh read out of the FaceLandmarker bundle."""

from __future__ import annotations

import struct
import zipfile

import pytest

from common.canonical_mesh import (
    METADATA_ENTRY,
    MeshFormatError,
    mesh_to_json,
    parse_geometry_metadata,
    read_canonical_mesh,
)
from server.settings import REPO_ROOT

BUNDLE = REPO_ROOT / "public" / "models" / "face_landmarker.task"


@pytest.fixture(scope="module")
def mesh():
    if not BUNDLE.is_file():
        pytest.skip(f"{BUNDLE} is absent: run `npm run setup` to fetch the FaceLandmarker bundle")
    return read_canonical_mesh(BUNDLE)


def test_bundle_mesh_has_mediapipe_topology(mesh):
    assert mesh.vertex_count == 468
    assert mesh.triangle_count == 898
    assert len(mesh.uvs) == 2 * 468
    assert all(0 <= index < mesh.vertex_count for index in mesh.triangles)


def test_uvs_are_in_the_unit_square(mesh):
    assert all(0.0 <= value <= 1.0 for value in mesh.uvs)


def test_json_states_its_counts(mesh):
    doc = mesh_to_json(mesh, "test")
    assert (doc["vertexCount"], doc["triangleCount"]) == (468, 898)
    assert len(doc["positionsCm"]) == 3 * 468 and len(doc["triangles"]) == 3 * 898


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        out.append(byte | (0x80 if value else 0))
        if not value:
            return bytes(out)


def _field(number: int, payload: bytes) -> bytes:
    return _varint(number << 3 | 2) + _varint(len(payload)) + payload


def _metadata(vertices: list[float], indices: list[int]) -> bytes:
    mesh = _field(3, struct.pack(f"<{len(vertices)}f", *vertices)) + _field(4, b"".join(map(_varint, indices)))
    return _field(1, mesh)


def test_minimal_hand_built_metadata_parses():
    vertices = [float(i) for i in range(15)]  # three vertices of x, y, z, u, v
    parsed = parse_geometry_metadata(_metadata(vertices, [0, 1, 2]))
    assert parsed.positions_cm == [0, 1, 2, 5, 6, 7, 10, 11, 12]
    assert parsed.uvs == [3, 4, 8, 9, 13, 14]
    assert parsed.triangles == [0, 1, 2]


@pytest.mark.parametrize(
    "blob",
    [
        b"\xff\xff\xff",  # truncated varint
        b"\x0f",  # wire type 7 does not exist
        _field(2, b"no canonical_mesh field"),
        b"\x0a\x7f" + b"short",  # length runs past the end
        _metadata([0.0] * 7, [0, 0, 0]),  # not 5 floats per vertex
        _metadata([0.0] * 15, [0, 1]),  # not a triangle list
        _metadata([0.0] * 15, [0, 1, 3]),  # index past the last vertex
    ],
)
def test_corrupt_metadata_raises_mesh_format_error(blob):
    with pytest.raises(MeshFormatError):
        parse_geometry_metadata(blob)


def test_zip_without_the_metadata_entry_raises(tmp_path):
    bundle = tmp_path / "empty.task"
    with zipfile.ZipFile(bundle, "w") as archive:
        archive.writestr("face_detector.tflite", b"not it")
    with pytest.raises(MeshFormatError, match=METADATA_ENTRY):
        read_canonical_mesh(bundle)


def test_file_that_is_not_a_zip_raises(tmp_path):
    bundle = tmp_path / "broken.task"
    bundle.write_bytes(b"this is not a zip")
    with pytest.raises(MeshFormatError, match="not a zip"):
        read_canonical_mesh(bundle)
