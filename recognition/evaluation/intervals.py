"""Expression intervals in seconds: from per-frame labels (detections) and from manifest rows (truth).

A frame stamped ``t_i`` stands for ``[t_i, t_{i+1})``; the last frame lasts until the video's end when
known, else one median frame step. Neutral is the absence of an interval, so only non-neutral runs
become intervals.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .labels import NEUTRAL, normalise_label
from .manifest import ManifestRow, VideoTest

__all__ = ["Interval", "interval_iou", "frame_intervals", "ground_truth_intervals"]


@dataclass(frozen=True)
class Interval:
    """A half-open span ``[start_s, end_s)`` of one non-neutral label, in seconds from the video start."""

    label: str
    start_s: float
    end_s: float

    @property
    def duration_s(self) -> float:
        """Length in seconds."""
        return self.end_s - self.start_s


def interval_iou(a: Interval, b: Interval) -> float:
    """Intersection over union of the two time spans (labels ignored); 0 when they do not overlap."""
    inter = min(a.end_s, b.end_s) - max(a.start_s, b.start_s)
    if inter <= 0:
        return 0.0
    union = max(a.end_s, b.end_s) - min(a.start_s, b.start_s)
    return inter / union


def frame_intervals(
    labels: Sequence[str | None],
    timestamps_s: Sequence[float],
    end_s: float | None = None,
    excluded_s: Iterable[tuple[float, float]] = (),
) -> list[Interval]:
    """Maximal runs of one non-neutral label as intervals, in time order.

    ``labels[i]`` is frame i's decided label (normalised here; ``None`` = no face, which detects
    nothing and so counts as neutral). ``timestamps_s`` must be finite and strictly increasing.
    ``end_s`` (the video's duration) bounds the last frame; without it the last frame lasts one
    median frame step, so a single frame needs ``end_s``. Frames stamped inside an ``excluded_s``
    span ``[a, b)`` (training material of the same video) belong to no interval and split runs.
    Raises ValueError on mismatched lengths or bad timestamps.
    """
    t = np.asarray(timestamps_s, dtype=float)
    if t.ndim != 1 or t.size != len(labels):
        raise ValueError(f"{len(labels)} labels but {t.size} timestamps")
    if t.size == 0:
        return []
    if not np.all(np.isfinite(t)):
        raise ValueError("timestamps must be finite")
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise ValueError(f"timestamps must strictly increase (frame {i}: {t[i]:g} s after {t[i - 1]:g} s)")
    if end_s is None:
        if t.size < 2:
            raise ValueError("a single frame needs end_s to have a duration")
        end_s = float(t[-1] + np.median(steps))
    elif not (math.isfinite(end_s) and end_s > t[-1]):
        raise ValueError(f"end_s ({end_s:g}) must be finite and after the last frame ({t[-1]:g} s)")
    bounds = np.append(t, end_s)

    masked = np.zeros(t.size, dtype=bool)
    for a, b in excluded_s:
        masked |= (t >= a) & (t < b)
    keys = [None if m else normalise_label(lab) if lab is not None else NEUTRAL for lab, m in zip(labels, masked)]

    out: list[Interval] = []
    run_start = 0
    for i in range(1, t.size + 1):
        if i == t.size or keys[i] != keys[run_start]:
            key = keys[run_start]
            if key is not None and key != NEUTRAL:
                out.append(Interval(key, float(bounds[run_start]), float(bounds[i])))
            run_start = i
    return out


def ground_truth_intervals(test: VideoTest | Sequence[ManifestRow], duration_s: float | None = None) -> list[Interval]:
    """Ground truth of one test video: an interval per non-neutral test row, sorted by start (time no
    row covers, and rows labelled neutral, are neutral). A whole-file row spans ``[0, duration_s)``,
    so it needs ``duration_s``; raises ValueError without it."""
    rows = test.rows if isinstance(test, VideoTest) else test
    out = []
    for r in rows:
        if r.label == NEUTRAL:
            continue
        if r.start_s is None:
            if duration_s is None:
                raise ValueError(f"row {r.row} labels the whole of {r.path_text!r}; its duration is needed")
            out.append(Interval(r.label, 0.0, float(duration_s)))
        else:
            out.append(Interval(r.label, float(r.start_s), float(r.end_s)))  # type: ignore[arg-type]
    return sorted(out, key=lambda iv: (iv.start_s, iv.end_s))
