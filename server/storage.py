"""Files in the data folder: recording arrays, content hashes, leftover sweeping.

Layout under ``data_dir``::

    recordings/<uuid>.npz         one recording's arrays (see :func:`save_recording`)
    models/<uuid>.json            a trained model, as written by recognition.classify.model
    models/<uuid>.meta.json       its metadata sidecar
    tmp/                          files a request works on (an import being read); emptied at start

Every file is written atomically (:func:`common.data_folder.atomic_write`). The database row
that points at a file is committed only after the rename; a crash in between leaves an unreferenced
file, which :func:`sweep_leftovers` removes at the next start.
"""

from __future__ import annotations

import hashlib
import io
import sqlite3
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from common.data_folder import TMP_PREFIX
from server import __version__
from server.queries import models, recordings

RECORDINGS_DIR = "recordings"
MODELS_DIR = "models"
TMP_DIR = "tmp"
LANDMARK_COUNT = 478
CROP_SIZE = 100  # recognition.features.normalize.CROP_SIZE_PX: the 100x100 grey face crop


def tmp_folder(data_dir: Path) -> Path:
    """The data folder's scratch folder (same disk as the data, so a file there can be renamed into place)."""
    folder = data_dir / TMP_DIR
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def remove_quietly(data_dir: Path, *relative: str | None) -> None:
    """Delete files that the database no longer references (after the commit that dropped them)."""
    for rel in relative:
        if rel:
            (data_dir / rel).unlink(missing_ok=True)


@dataclass(frozen=True)
class RecordingArrays:
    """One recording in memory: per-frame timestamps and feature blocks, optional landmarks and crops."""

    timestamps_ms: np.ndarray  # (n,) float64, non-decreasing
    blocks: dict[str, np.ndarray]  # name -> (n, size) float64, in schema order
    landmarks: np.ndarray | None  # (n, 478, 3) float64
    crops: np.ndarray | None  # (n, 100, 100) uint8

    @property
    def frame_count(self) -> int:
        """Number of frames."""
        return int(self.timestamps_ms.shape[0])

    def features(self, names: list[str] | tuple[str, ...]) -> np.ndarray:
        """The (n, d) training matrix: the named blocks concatenated in the given order."""
        return np.hstack([self.blocks[name] for name in names])

    def sha256(self) -> str:
        """Hash of the content in a canonical form, so the same frames hash the same after export/import."""
        h = hashlib.sha256()

        def put(tag: str, array: np.ndarray | None) -> None:
            if array is None:
                h.update(f"{tag}:none;".encode())
                return
            a = np.ascontiguousarray(array)
            h.update(f"{tag}:{a.dtype.str}:{a.shape};".encode())
            h.update(a.tobytes())

        put("t", self.timestamps_ms.astype("<f8"))
        for name in sorted(self.blocks):
            put(f"block.{name}", self.blocks[name].astype("<f8"))
        put("landmarks", None if self.landmarks is None else self.landmarks.astype("<f8"))
        put("crops", self.crops)
        return h.hexdigest()


def encode_recording(rec: RecordingArrays) -> bytes:
    """The .npz bytes stored for a recording (uncompressed: features barely compress)."""
    arrays: dict[str, np.ndarray] = {"timestamps_ms": rec.timestamps_ms}
    for name, block in rec.blocks.items():
        arrays[f"block.{name}"] = block
    if rec.landmarks is not None:
        arrays["landmarks"] = rec.landmarks
    if rec.crops is not None:
        arrays["crops"] = rec.crops
    buf = io.BytesIO()
    np.savez(buf, allow_pickle=False, **arrays)
    return buf.getvalue()


def load_recording(path: Path) -> RecordingArrays:
    """Read a recording written by :func:`encode_recording`; block order is as stored."""
    with np.load(path, allow_pickle=False) as z:
        blocks = {key.removeprefix("block."): z[key] for key in z.files if key.startswith("block.")}
        return RecordingArrays(
            timestamps_ms=z["timestamps_ms"],
            blocks=blocks,
            landmarks=z["landmarks"] if "landmarks" in z.files else None,
            crops=z["crops"] if "crops" in z.files else None,
        )


def training_data_hash(schema_version: int, blocks: list[str], labelled: list[tuple[str, str]]) -> str:
    """sha256 over what a model is trained from, in a canonical order independent of ids.

    ``labelled`` holds (label, recording sha256) pairs; they are sorted, so neither upload order
    nor the ids an import assigns change the hash.
    """
    h = hashlib.sha256()
    h.update(f"mimic.training-data/1\nschema {schema_version}\nblocks {','.join(blocks)}\n".encode())
    for label, digest in sorted(labelled):
        h.update(f"{label}\t{digest}\n".encode())
    return h.hexdigest()


@lru_cache(maxsize=1)
def code_version() -> str:
    """Server version plus a hash of the recognition package's source: names the exact training code."""
    import recognition

    root = Path(recognition.__file__).parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return f"{__version__}+recognition.{h.hexdigest()[:12]}"


def sweep_leftovers(data_dir: Path, conn: sqlite3.Connection) -> list[str]:
    """Remove temp files and files no row references (left by a crash between write and commit).

    Only called at startup, before any request can be writing a file. Returns what was removed.
    """
    referenced = recordings.all_files(conn) | models.all_files(conn)
    removed = []
    scratch = data_dir / TMP_DIR
    if scratch.is_dir():
        for path in scratch.iterdir():
            if path.is_file():
                path.unlink(missing_ok=True)
                removed.append(f"{TMP_DIR}/{path.name}")
    for folder in (RECORDINGS_DIR, MODELS_DIR):
        base = data_dir / folder
        if not base.is_dir():
            continue
        for path in base.iterdir():
            rel = f"{folder}/{path.name}"
            if path.is_file() and (path.name.startswith(TMP_PREFIX) or rel not in referenced):
                path.unlink(missing_ok=True)
                removed.append(rel)
    return removed
