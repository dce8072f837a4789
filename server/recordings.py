"""Turn an uploaded recording into checked arrays (and back), naming the first problem found.

Checked against the set and ``recognition.features.schema``: the schema version, exactly the set's
blocks with their schema sizes, finite values, landmarks of 478x3, crops of 100x100 uint8, the
same optional parts on every frame, timestamps that never go back.
"""

from __future__ import annotations

import base64
import binascii
from collections.abc import Sequence

import numpy as np

from recognition.features.schema import FEATURE_SCHEMA_VERSION, block_size
from server.api.schemas import Frame, RecordingData
from server.storage import CROP_SIZE, LANDMARK_COUNT, RecordingArrays


class UploadError(ValueError):
    """The upload is unusable; the message says where and why (sent as a 422 detail)."""


def _first_bad(values: np.ndarray) -> str:
    flat = values.ravel()
    i = int(np.flatnonzero(~np.isfinite(flat))[0])
    value = float(flat[i])
    return f"value {i} is {'NaN' if value != value else ('-' if value < 0 else '') + 'infinity'}"


def parse_recording(data: RecordingData, blocks: Sequence[str], where: str = "recording") -> RecordingArrays:
    """Check ``data`` against the set's ``blocks`` and return its arrays; raises UploadError."""
    if data.feature_schema_version != FEATURE_SCHEMA_VERSION:
        raise UploadError(
            f"{where}: featureSchemaVersion is {data.feature_schema_version}, but this server uses feature "
            f"schema {FEATURE_SCHEMA_VERSION}; recompute the features with the current web app"
        )
    frames = data.frames
    if not frames:
        raise UploadError(f"{where} is empty: it has no frames")
    expected = set(blocks)
    with_landmarks = frames[0].landmarks is not None
    with_crops = frames[0].crop is not None
    for i, frame in enumerate(frames):
        _check_frame(frame, i, blocks, expected, with_landmarks, with_crops, where)

    timestamps = np.array([f.timestamp_ms for f in frames], dtype=np.float64)
    if not np.all(np.isfinite(timestamps)):
        raise UploadError(f"{where}: timestampMs of frame {int(np.flatnonzero(~np.isfinite(timestamps))[0])} is not finite")
    back = np.flatnonzero(np.diff(timestamps) < 0)
    if back.size:
        raise UploadError(f"{where}: timestampMs goes back at frame {int(back[0]) + 1}; frames must be in capture order")

    arrays: dict[str, np.ndarray] = {}
    for name in blocks:
        block = np.array([f.features[name] for f in frames], dtype=np.float64)
        if not np.all(np.isfinite(block)):
            row = int(np.flatnonzero(~np.all(np.isfinite(block), axis=1))[0])
            raise UploadError(f"{where}: frame {row}, feature block {name!r}: {_first_bad(block[row])}; values must be finite")
        arrays[name] = block

    landmarks = None
    if with_landmarks:
        landmarks = np.array([f.landmarks for f in frames], dtype=np.float64)
        if not np.all(np.isfinite(landmarks)):
            row = int(np.flatnonzero(~np.all(np.isfinite(landmarks), axis=(1, 2)))[0])
            raise UploadError(f"{where}: frame {row}, landmarks: {_first_bad(landmarks[row])}; values must be finite")
    crops = np.stack([_decode_crop(f.crop, i, where) for i, f in enumerate(frames)]) if with_crops else None
    return RecordingArrays(timestamps_ms=timestamps, blocks=arrays, landmarks=landmarks, crops=crops)


def _check_frame(
    frame: Frame, i: int, blocks: Sequence[str], expected: set[str], with_landmarks: bool, with_crops: bool, where: str
) -> None:
    got = set(frame.features)
    if got != expected:
        missing, extra = sorted(expected - got), sorted(got - expected)
        parts = []
        if missing:
            parts.append(f"missing feature blocks {missing}")
        if extra:
            parts.append(f"unexpected feature blocks {extra}")
        raise UploadError(f"{where}: frame {i} has {' and '.join(parts)}; this set's blocks are {list(blocks)}")
    for name in blocks:
        n, size = len(frame.features[name]), block_size(name)
        if n != size:
            raise UploadError(
                f"{where}: frame {i}, feature block {name!r} has {n} values; feature schema "
                f"{FEATURE_SCHEMA_VERSION} defines it with {size}"
            )
    if (frame.landmarks is not None) != with_landmarks:
        raise UploadError(f"{where}: frame {i} {'lacks' if with_landmarks else 'has'} landmarks; give them on every frame or on none")
    if frame.landmarks is not None and (
        len(frame.landmarks) != LANDMARK_COUNT or any(len(point) != 3 for point in frame.landmarks)
    ):
        bad = next((j for j, p in enumerate(frame.landmarks) if len(p) != 3), None)
        shape = f"point {bad} has {len(frame.landmarks[bad])} coordinates" if bad is not None else f"{len(frame.landmarks)} points"
        raise UploadError(f"{where}: frame {i}, landmarks must be {LANDMARK_COUNT}x3 ([x, y, z] per mesh point), got {shape}")
    if (frame.crop is not None) != with_crops:
        raise UploadError(f"{where}: frame {i} {'lacks' if with_crops else 'has'} a crop; give one on every frame or on none")


def _decode_crop(text: str | None, i: int, where: str) -> np.ndarray:
    try:
        raw = base64.b64decode(text or "", validate=True)
    except (binascii.Error, ValueError):
        raise UploadError(f"{where}: frame {i}, crop is not valid base64") from None
    if len(raw) != CROP_SIZE * CROP_SIZE:
        raise UploadError(
            f"{where}: frame {i}, crop has {len(raw)} bytes; a crop is {CROP_SIZE}x{CROP_SIZE} grey, "
            f"{CROP_SIZE * CROP_SIZE} raw uint8 bytes, row-major"
        )
    return np.frombuffer(raw, dtype=np.uint8).reshape(CROP_SIZE, CROP_SIZE)


def recording_to_wire(rec: RecordingArrays) -> dict:
    """The stored arrays in the upload's JSON shape (camelCase), for download and export."""
    names = list(rec.blocks)
    block_lists = {name: rec.blocks[name].tolist() for name in names}
    landmarks = rec.landmarks.tolist() if rec.landmarks is not None else None
    frames = []
    for i, t in enumerate(rec.timestamps_ms.tolist()):
        frame: dict = {"timestampMs": t, "features": {name: block_lists[name][i] for name in names}}
        if landmarks is not None:
            frame["landmarks"] = landmarks[i]
        if rec.crops is not None:
            frame["crop"] = base64.b64encode(rec.crops[i].tobytes()).decode("ascii")
        frames.append(frame)
    return {"featureSchemaVersion": FEATURE_SCHEMA_VERSION, "frames": frames}
