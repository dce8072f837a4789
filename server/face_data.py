"""Face data files in the data folder: writing a session's chunks, removing them, sweeping leftovers.

The chunk format, its checks and the reads training shares are in :mod:`common.face_data`; the
rows (performers with their consent, sessions, chunks) in :mod:`server.queries.face_data`. A chunk
is written atomically before the row that names it commits, and removed after the row that named
it is deleted, so a crash leaves at worst an unreferenced file, which :func:`sweep_face_data` removes.
"""

from __future__ import annotations

import shutil
import sqlite3
from pathlib import Path

from common.data_folder import TMP_PREFIX, atomic_write, new_file_name
from common.face_data import FACE_DATA_DIR, FaceFrames, encode_frames, session_folder
from server.queries import face_data as rows

MAX_FRAMES_PER_UPLOAD = 600  # 20 s at 30 fps; a take is 1.5 s, so a client never needs more at once


def write_chunk(data_dir: Path, session_id: int, frames: FaceFrames) -> str:
    """Write one upload's chunk atomically under a fresh name; returns its path relative to data_dir."""
    rel = new_file_name(session_folder(session_id), ".npz")
    atomic_write(data_dir / rel, encode_frames(frames))
    return rel


def remove_sessions(data_dir: Path, session_ids: list[int]) -> None:
    """Delete the sessions' folders (after the commit that dropped their rows)."""
    for sid in session_ids:
        shutil.rmtree(data_dir / session_folder(sid), ignore_errors=True)


def sweep_face_data(data_dir: Path, conn: sqlite3.Connection) -> list[str]:
    """Remove temp files, chunk files no row references and folders of deleted sessions (startup only)."""
    base = data_dir / FACE_DATA_DIR
    if not base.is_dir():
        return []
    referenced = rows.all_chunk_files(conn)
    sessions = {str(sid) for sid in rows.all_session_ids(conn)}
    removed = []
    for folder in base.iterdir():
        if not folder.is_dir():
            continue
        if folder.name not in sessions:
            shutil.rmtree(folder, ignore_errors=True)
            removed.append(f"{FACE_DATA_DIR}/{folder.name}/")
            continue
        for path in folder.iterdir():
            rel = f"{FACE_DATA_DIR}/{folder.name}/{path.name}"
            if path.is_file() and (path.name.startswith(TMP_PREFIX) or rel not in referenced):
                path.unlink(missing_ok=True)
                removed.append(rel)
    return removed
