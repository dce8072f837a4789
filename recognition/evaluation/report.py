"""Scoring a parsed manifest's subjects from their predictions, and the report in JSON and text.

The evaluation command trains each subject, runs the recogniser over its test files, and hands the
per-frame labels here; nothing in this module trains, decodes media or touches a browser.

JSON layout (``report_to_json``), version 1; every score is a number or null (see ``metrics``)::

    {
      "format": "mimic.evaluation", "version": 1,
      "manifest": "<path or null>", "min_iou": 0.5,
      "overall": {
        <scope>,
        "subjects": n,
        "across_subjects": {"precision"|"recall"|"f1"|"c_ratio": {"mean", "std", "subjects"}}
      },
      "per_subject": {
        "<subject>": {
          <scope>,
          "recogniser": "custom" | "canonical" | "blended",
          "train_labels": [...],
          "network": "<canonical network's name>",                  # canonical and blended only
          "blend": {"weight", "fitted", "objective", "curve": [{"weight", "f1", "frame_accuracy"}],
                    "at_app_weight": {"weight", "accuracy", "macro", "pooled"}},  # blended only
          "predictions": {
            "videos": [{"path", "end_s", "excluded_s": [[a, b], ...],
                        "frames": {"time_s": [...], "label": [... or null]},
                        "detected": [{"label", "start_s", "end_s", "matched": <truth index> | null, "iou"}],
                        "ground_truth": [{"label", "start_s", "end_s"}]}],
            "images": [{"path", "label", "predicted"}]
          }
        }
      }
    }

    <scope> = "videos": n, "images": n,
              "accuracy": number | null,                                  # images; null without any
              "confusion": {"labels", "matrix", "no_prediction"} | null,  # rows truth, columns predicted
              "per_label": {"<label>": {"precision", "recall", "f1", "c_ratio",
                                        "detected", "ground_truth", "matched"}},  # videos; {} without
              "macro":  {"precision", "recall", "f1", "c_ratio"},           # mean over labels
              "pooled": {"precision", "recall", "f1", "c_ratio", "detected", "ground_truth", "matched"}

``overall`` pools counts: its per-label counts are the subjects' counts added, its macro the mean
over those pooled labels, its confusion the subjects' matrices added. ``across_subjects`` is the
mean and population standard deviation of the subjects' macro scores (the "± std" of the seed's
table), over subjects where the score is defined.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .intervals import Interval, frame_intervals, ground_truth_intervals
from .labels import NEUTRAL, normalise_label
from .manifest import ImageTest, Manifest, Subject, VideoTest
from .metrics import (
    DEFAULT_MIN_IOU,
    Confusion,
    IntervalCounts,
    IntervalScores,
    Match,
    add_counts,
    confusion_matrix,
    count_intervals,
    macro_scores,
    match_intervals,
    pooled_counts,
)

__all__ = [
    "REPORT_FORMAT",
    "REPORT_VERSION",
    "FrameLabels",
    "VideoResult",
    "ImageResult",
    "ScopeResult",
    "SubjectResult",
    "EvaluationReport",
    "evaluate_video",
    "evaluate_subject",
    "build_report",
    "report_to_json",
    "format_report",
]

REPORT_FORMAT = "mimic.evaluation"
REPORT_VERSION = 1
_METRICS = ("precision", "recall", "f1", "c_ratio")


@dataclass(frozen=True)
class FrameLabels:
    """The recogniser's decided label per analysed frame of one video. ``labels[i]`` is ``None``
    where no face was found; ``end_s`` is the video's duration when known (see ``frame_intervals``)."""

    timestamps_s: Sequence[float]
    labels: Sequence[str | None]
    end_s: float | None = None


@dataclass(frozen=True)
class VideoResult:
    """One scored test video: its detections, truth, matches and per-label counts."""

    path_text: str
    frames: FrameLabels
    excluded_s: tuple[tuple[float, float], ...]
    detected: tuple[Interval, ...]
    truth: tuple[Interval, ...]
    matches: tuple[Match, ...]
    per_label: Mapping[str, IntervalCounts]


@dataclass(frozen=True)
class ImageResult:
    """One scored test image."""

    path_text: str
    label: str
    predicted: str | None


@dataclass(frozen=True)
class ScopeResult:
    """The numbers of one scope (a subject, or overall)."""

    n_videos: int
    n_images: int
    per_label: Mapping[str, IntervalCounts]  # empty without videos
    confusion: Confusion | None  # None without images

    @property
    def macro(self) -> IntervalScores:
        """Mean over labels of each metric (see ``metrics.macro_scores``)."""
        return macro_scores(self.per_label)

    @property
    def pooled(self) -> IntervalCounts:
        """All labels' interval counts together."""
        return pooled_counts(self.per_label)

    @property
    def accuracy(self) -> float | None:
        """Image accuracy; ``None`` without images."""
        return self.confusion.accuracy if self.confusion is not None else None


@dataclass(frozen=True)
class SubjectResult:
    """Everything scored for one subject."""

    name: str
    recogniser: str  # "custom" (trained from its rows) | "canonical" | "blended" (personal set × network)
    train_labels: tuple[str, ...]
    scope: ScopeResult
    videos: tuple[VideoResult, ...]
    images: tuple[ImageResult, ...]
    # JSON-ready extras the recogniser reports: "network" (canonical, blended), "blend" (blended).
    details: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class EvaluationReport:
    """The whole evaluation: subjects in manifest order and the pooled overall scope."""

    manifest: str | None
    min_iou: float
    overall: ScopeResult
    per_subject: tuple[SubjectResult, ...]


def evaluate_video(
    test: VideoTest, frames: FrameLabels, labels: Sequence[str] = (), min_iou: float = DEFAULT_MIN_IOU
) -> VideoResult:
    """Detections from ``frames`` (skipping the test's training spans) matched against the test
    rows' intervals. ``labels`` are reported even with zero counts. Raises ValueError on bad frames
    or on a whole-file truth row when the duration cannot be known."""
    detected = frame_intervals(frames.labels, frames.timestamps_s, frames.end_s, test.excluded_s)
    duration = frames.end_s
    if duration is None and len(frames.timestamps_s) >= 2:
        t = np.asarray(frames.timestamps_s, dtype=float)
        duration = float(t[-1] + np.median(np.diff(t)))
    truth = ground_truth_intervals(test, duration)
    matches = match_intervals(detected, truth, min_iou)
    per_label = count_intervals(detected, truth, matches, labels)
    return VideoResult(test.path_text, frames, test.excluded_s, tuple(detected), tuple(truth), tuple(matches), per_label)


def _lookup(table: Mapping[Any, Any], item: VideoTest | ImageTest, what: str) -> Any:
    # Keyed by resolved Path normally; the manifest's own spelling is accepted too because that is
    # what a caller reading the CSV back would naturally use.
    for key in (item.path, str(item.path), item.path_text):
        if key in table:
            return table[key]
    raise ValueError(f"no {what} for test file {item.path_text!r}")


def evaluate_subject(
    subject: Subject,
    videos: Mapping[Path | str, FrameLabels],
    images: Mapping[Path | str, str | None],
    min_iou: float = DEFAULT_MIN_IOU,
    *,
    recogniser: str | None = None,
    labels: Sequence[str] | None = None,
    details: Mapping[str, Any] | None = None,
) -> SubjectResult:
    """Score one subject: ``videos`` maps each of ``subject.test_videos`` (by ``.path`` or
    ``.path_text``) to its frame labels, ``images`` each of ``subject.test_images`` to its predicted
    label (``None`` = no face). ``recogniser`` defaults to "canonical" without train rows, else
    "custom"; ``labels`` (default the train labels) are reported even with zero counts, e.g. all
    seven for a canonical subject. Raises ValueError when a test file has no prediction."""
    known = tuple(sorted({normalise_label(x) for x in labels})) if labels is not None else subject.train_labels
    expressions = tuple(lab for lab in known if lab != NEUTRAL)
    video_results = tuple(
        evaluate_video(t, _lookup(videos, t, "frame labels"), expressions, min_iou) for t in subject.test_videos
    )
    image_results = tuple(
        ImageResult(t.path_text, t.label, _normalise_or_none(_lookup(images, t, "prediction")))
        for t in subject.test_images
    )
    return SubjectResult(
        name=subject.name,
        recogniser=recogniser or ("canonical" if subject.uses_canonical else "custom"),
        train_labels=subject.train_labels,
        scope=_scope(video_results, image_results, known),
        videos=video_results,
        images=image_results,
        details=dict(details or {}),
    )


def _normalise_or_none(label: str | None) -> str | None:
    return None if label is None else normalise_label(label)


def _scope(videos: Sequence[VideoResult], images: Sequence[ImageResult], labels: Sequence[str]) -> ScopeResult:
    per_label = add_counts(*(v.per_label for v in videos)) if videos else {}
    confusion = (
        confusion_matrix([i.label for i in images], [i.predicted for i in images], labels) if images else None
    )
    return ScopeResult(len(videos), len(images), per_label, confusion)


def build_report(
    subjects: Sequence[SubjectResult], manifest: Manifest | str | Path | None = None, min_iou: float = DEFAULT_MIN_IOU
) -> EvaluationReport:
    """Pool the subjects into the overall scope (counts added, confusion matrices added)."""
    per_label = add_counts(*(s.scope.per_label for s in subjects))
    confusions = [s.scope.confusion for s in subjects if s.scope.confusion is not None]
    confusion = None
    for c in confusions:
        confusion = c if confusion is None else confusion + c
    overall = ScopeResult(
        sum(s.scope.n_videos for s in subjects), sum(s.scope.n_images for s in subjects), per_label, confusion
    )
    source = manifest.source if isinstance(manifest, Manifest) else manifest
    return EvaluationReport(None if source is None else str(source), min_iou, overall, tuple(subjects))


# ---------------------------------------------------------------- JSON


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _counts_json(c: IntervalCounts) -> dict[str, Any]:
    return {**{k: _num(v) for k, v in c.scores().as_dict().items()}, "detected": c.detected,
            "ground_truth": c.ground_truth, "matched": c.matched}


def _scope_json(s: ScopeResult) -> dict[str, Any]:
    return {
        "videos": s.n_videos,
        "images": s.n_images,
        "accuracy": _num(s.accuracy),
        "confusion": s.confusion.as_dict() if s.confusion is not None else None,
        "per_label": {lab: _counts_json(c) for lab, c in s.per_label.items()},
        "macro": {k: _num(v) for k, v in s.macro.as_dict().items()},
        "pooled": _counts_json(s.pooled),
    }


def _interval_json(iv: Interval) -> dict[str, Any]:
    return {"label": iv.label, "start_s": iv.start_s, "end_s": iv.end_s}


def _video_json(v: VideoResult) -> dict[str, Any]:
    by_det = {m.detected: m for m in v.matches}
    detected = []
    for i, iv in enumerate(v.detected):
        m = by_det.get(i)
        detected.append({**_interval_json(iv), "matched": m.truth if m else None, "iou": m.iou if m else None})
    return {
        "path": v.path_text,
        "end_s": _num(v.frames.end_s),
        "excluded_s": [[_num(a), _num(b)] for a, b in v.excluded_s],
        "frames": {
            "time_s": [float(t) for t in v.frames.timestamps_s],
            "label": [None if lab is None else normalise_label(lab) for lab in v.frames.labels],
        },
        "detected": detected,
        "ground_truth": [_interval_json(iv) for iv in v.truth],
    }


def _spread(subjects: Sequence[SubjectResult]) -> dict[str, Any]:
    out = {}
    for name in _METRICS:
        values = [getattr(s.scope.macro, name) for s in subjects if s.scope.per_label]
        values = [v for v in values if v is not None]
        out[name] = {
            "mean": float(np.mean(values)) if values else None,
            "std": float(np.std(values)) if values else None,
            "subjects": len(values),
        }
    return out


def report_to_json(report: EvaluationReport) -> dict[str, Any]:
    """The report as plain JSON-ready data, in the layout of this module's docstring (no NaN/inf)."""
    return {
        "format": REPORT_FORMAT,
        "version": REPORT_VERSION,
        "manifest": report.manifest,
        "min_iou": report.min_iou,
        "overall": {
            **_scope_json(report.overall),
            "subjects": len(report.per_subject),
            "across_subjects": _spread(report.per_subject),
        },
        "per_subject": {
            s.name: {
                **_scope_json(s.scope),
                "recogniser": s.recogniser,
                "train_labels": list(s.train_labels),
                **s.details,
                "predictions": {
                    "videos": [_video_json(v) for v in s.videos],
                    "images": [{"path": i.path_text, "label": i.label, "predicted": i.predicted} for i in s.images],
                },
            }
            for s in report.per_subject
        },
    }


# ---------------------------------------------------------------- text


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _scope_lines(s: ScopeResult) -> list[str]:
    lines: list[str] = []
    if s.n_videos:
        width = max([len("pooled"), *(len(lab) for lab in s.per_label)])
        lines.append(f"  {'label':<{width}}  {'P':>5} {'R':>5} {'F1':>5} {'C-Ratio':>7} {'det':>5} {'GT':>5} {'match':>5}")
        rows = [(lab, c.scores(), c) for lab, c in s.per_label.items()]
        for lab, sc, c in rows:
            lines.append(
                f"  {lab:<{width}}  {_fmt(sc.precision):>5} {_fmt(sc.recall):>5} {_fmt(sc.f1):>5} "
                f"{_fmt(sc.c_ratio):>7} {c.detected:>5} {c.ground_truth:>5} {c.matched:>5}"
            )
        m, p = s.macro, s.pooled
        ps = p.scores()
        lines.append(f"  {'macro':<{width}}  {_fmt(m.precision):>5} {_fmt(m.recall):>5} {_fmt(m.f1):>5} {_fmt(m.c_ratio):>7}")
        lines.append(
            f"  {'pooled':<{width}}  {_fmt(ps.precision):>5} {_fmt(ps.recall):>5} {_fmt(ps.f1):>5} "
            f"{_fmt(ps.c_ratio):>7} {p.detected:>5} {p.ground_truth:>5} {p.matched:>5}"
        )
    if s.confusion is not None:
        c = s.confusion
        lines.append(f"  images: accuracy {_fmt(c.accuracy)} ({c.correct}/{c.total})")
        corner = "truth \\ predicted"
        width = max(len(corner), *(len(lab) for lab in c.labels))
        col = max(5, *(len(lab) for lab in c.labels))
        lines.append(f"  {corner:<{width}}  " + " ".join(f"{lab:>{col}}" for lab in c.labels)
                     + (f" {'no face':>{col}}" if c.no_prediction else ""))
        for lab, row in zip(c.labels, c.matrix):
            extra = f" {c.no_prediction.get(lab, 0):>{col}}" if c.no_prediction else ""
            lines.append(f"  {lab:<{width}}  " + " ".join(f"{n:>{col}}" for n in row) + extra)
    if not s.n_videos and s.confusion is None:
        lines.append("  nothing tested")
    return lines


def _how(s: SubjectResult) -> str:
    net = s.details.get("network")
    if s.recogniser == "canonical":
        return f"canonical recogniser: {net}, HMM-smoothed" if net else "canonical recogniser"
    if s.recogniser == "blended":
        w = s.details.get("blend", {}).get("weight")
        return f"blended: personal set {', '.join(s.train_labels)} × {net}, W = {_fmt(w)}"
    return f"custom set: {', '.join(s.train_labels)}"


def _blend_lines(blend: Mapping[str, Any] | None) -> list[str]:
    """The blend weight's provenance, its cross-validation curve, and the test scores at the app's weight."""
    if not blend:
        return []
    if not blend.get("fitted"):
        return [f"  blend weight W = {_fmt(blend['weight'])} (given with --blend)"]
    lines = [f"  blend weight W = {_fmt(blend['weight'])}, fitted by cross-validation on the train rows: "
             f"{blend['objective']}"]
    lines.append("    W      " + " ".join(f"{p['weight']:>5.2f}" for p in blend["curve"]))
    lines.append("    F1     " + " ".join(f"{_fmt(p['f1']):>5}" for p in blend["curve"]))
    lines.append("    frames " + " ".join(f"{_fmt(p['frame_accuracy']):>5}" for p in blend["curve"]))
    app = blend.get("at_app_weight")
    if app:
        pooled = app["pooled"]["f1"] if app.get("pooled") else None
        lines.append(f"  the same test rows at the app's W = {_fmt(app['weight'])}: image accuracy {_fmt(app['accuracy'])}, "
                     f"interval macro F1 {_fmt(app['macro']['f1'])}, pooled F1 {_fmt(pooled)}")
    return lines


def format_report(report: EvaluationReport) -> str:
    """A readable plain-text table per subject and overall, for the terminal (``-`` = undefined)."""
    out: list[str] = []
    for s in report.per_subject:
        out.append(f"Subject {s.name} ({_how(s)}); {s.scope.n_videos} video(s), {s.scope.n_images} image(s)")
        out.extend(_blend_lines(s.details.get("blend")))
        out.extend(_scope_lines(s.scope))
        out.append("")
    o = report.overall
    out.append(f"Overall ({len(report.per_subject)} subject(s), IoU ≥ {report.min_iou:g}); "
               f"{o.n_videos} video(s), {o.n_images} image(s)")
    out.extend(_scope_lines(o))
    if o.n_videos and len(report.per_subject) > 1:
        spread = _spread(report.per_subject)
        parts = [f"{k} {_fmt(v['mean'])} ± {_fmt(v['std'])}" for k, v in spread.items()]
        out.append("  across subjects (macro, mean ± std): " + ", ".join(parts))
    return "\n".join(out) + "\n"
