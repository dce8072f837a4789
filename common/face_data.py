"""Recorded face data's format, read and checked the same way by the server and by training.

A capture session's frames are stored in uploads of one expression each; every upload is one chunk
file under the data folder, named by a ``face_chunks`` row::

    face_data/<session id>/<uuid>.npz   vertices (n, 1404) float32 cm, blendshapes (n, 52) float32

``vertices`` are the 468 canonical-mesh vertices with rigid head motion removed
(``training.vae.capture.canonical_space_vertices``), x y z per vertex; ``blendshapes`` MediaPipe's
52 scores in its output order (:mod:`common.blendshapes`). Writing and removing chunks is the
server's (``server/face_data.py``); ``python -m training.vae.dataset from-server`` reads them here.
"""

from __future__ import annotations

import hashlib
import io
import re
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.blendshapes import BLENDSHAPE_COUNT

FACE_DATA_DIR = "face_data"
VERTEX_COUNT = 468
VERTEX_VALUES = 3 * VERTEX_COUNT  # 1404
NEUTRAL = "neutral"
MAX_ABS_VERTEX_CM = 100.0  # canonical-space vertices lie within ~±15 cm; far beyond is a unit mistake
# Letters, digits, space, '_', '-' and '.'; starts with a letter or digit. Safe in CSV cells and file names.
EXPRESSION_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9 _.\-]{0,63}")


class FaceDataError(ValueError):
    """An upload is unusable; the message says which frame and value, and why."""


@dataclass(frozen=True)
class FaceFrames:
    """Frames of one upload (or a session's frames of one expression)."""

    vertices: np.ndarray  # (n, 1404) float32, cm
    blendshapes: np.ndarray  # (n, 52) float32, 0..1

    @property
    def frame_count(self) -> int:
        """Number of frames."""
        return int(self.vertices.shape[0])

    def sha256(self) -> str:
        """Hash of the content (little-endian float32 bytes of both arrays)."""
        h = hashlib.sha256()
        for a in (self.vertices, self.blendshapes):
            h.update(np.ascontiguousarray(a, dtype="<f4").tobytes())
        return h.hexdigest()


def normalise_expression(name: str) -> str:
    """The stored expression name: stripped, checked against the charset; any case of 'neutral' is 'neutral'."""
    name = name.strip()
    if not EXPRESSION_PATTERN.fullmatch(name):
        raise FaceDataError(
            f"expression name {name!r} is not allowed: use 1-64 letters, digits, spaces, '_', '-' or '.', "
            "starting with a letter or digit"
        )
    return NEUTRAL if name.casefold() == NEUTRAL else name


def _first_bad(values: np.ndarray) -> str:
    i = int(np.flatnonzero(~np.isfinite(values))[0])
    v = float(values[i])
    return f"value {i} is {'NaN' if v != v else ('-' if v < 0 else '') + 'infinity'}"


def parse_frames(frames: list[tuple[list[float], list[float]]]) -> FaceFrames:
    """(vertices, blendshapes) per frame → checked float32 arrays; raises FaceDataError naming the frame."""
    if not frames:
        raise FaceDataError("frames is empty: send at least one frame")
    for i, (vertices, shapes) in enumerate(frames):
        if len(vertices) != VERTEX_VALUES:
            raise FaceDataError(
                f"frame {i}: vertices has {len(vertices)} numbers; it must be {VERTEX_VALUES} "
                f"({VERTEX_COUNT} canonical vertices, x y z each, in cm)"
            )
        if len(shapes) != BLENDSHAPE_COUNT:
            raise FaceDataError(
                f"frame {i}: blendshapes has {len(shapes)} numbers; it must be {BLENDSHAPE_COUNT} "
                "(MediaPipe's scores in its output order, _neutral first)"
            )
    vertices = np.array([f[0] for f in frames], dtype=np.float64)
    shapes = np.array([f[1] for f in frames], dtype=np.float64)
    for what, a in (("vertices", vertices), ("blendshapes", shapes)):
        bad_rows = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
        if bad_rows.size:
            row = int(bad_rows[0])
            raise FaceDataError(f"frame {row}, {what}: {_first_bad(a[row])}; values must be finite")
    big = np.flatnonzero(np.abs(vertices).max(axis=1) > MAX_ABS_VERTEX_CM)
    if big.size:
        row = int(big[0])
        raise FaceDataError(
            f"frame {row}, vertices: |{float(np.abs(vertices[row]).max()):.4g}| cm is far outside a face "
            f"(limit {MAX_ABS_VERTEX_CM:g} cm); send canonical-space vertices in centimetres"
        )
    out = np.flatnonzero((shapes < 0).any(axis=1) | (shapes > 1).any(axis=1))
    if out.size:
        row = int(out[0])
        k = int(np.flatnonzero((shapes[row] < 0) | (shapes[row] > 1))[0])
        raise FaceDataError(f"frame {row}, blendshapes: value {k} is {shapes[row, k]:.6g}; scores must be in 0..1")
    return FaceFrames(vertices.astype(np.float32), shapes.astype(np.float32))


def encode_frames(frames: FaceFrames) -> bytes:
    """The .npz bytes of a chunk (uncompressed float32)."""
    buf = io.BytesIO()
    np.savez(buf, allow_pickle=False, vertices=frames.vertices.astype("<f4"),
             blendshapes=frames.blendshapes.astype("<f4"))
    return buf.getvalue()


def load_frames(path: Path) -> FaceFrames:
    """Read a chunk written by :func:`encode_frames`."""
    with np.load(path, allow_pickle=False) as z:
        return FaceFrames(z["vertices"], z["blendshapes"])


def session_folder(session_id: int) -> str:
    """The session's folder relative to data_dir."""
    return f"{FACE_DATA_DIR}/{int(session_id)}"


# The two reads training needs, so it never imports the server to reach the stored sessions.


def capture_sessions(conn: sqlite3.Connection) -> list[sqlite3.Row]:
    """Every capture session (``id``, ``performer_id``), oldest first."""
    return conn.execute("SELECT id, performer_id FROM face_sessions ORDER BY id").fetchall()


def session_frames(conn: sqlite3.Connection, data_dir: Path, session_id: int, expression: str | None = None
                   ) -> dict[str, FaceFrames]:
    """A session's frames by expression (upload order), or only ``expression``'s."""
    sql, params = "SELECT expression, file FROM face_chunks WHERE session_id = ?", [session_id]
    if expression is not None:
        sql += " AND expression = ?"
        params.append(expression)
    parts: dict[str, list[FaceFrames]] = {}
    for row in conn.execute(sql + " ORDER BY id", params):
        parts.setdefault(row["expression"], []).append(load_frames(data_dir / row["file"]))
    return {name: FaceFrames(np.concatenate([p.vertices for p in ps]), np.concatenate([p.blendshapes for p in ps]))
            for name, ps in parts.items()}
