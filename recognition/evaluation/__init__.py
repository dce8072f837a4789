"""EVALUATE: the scoring half of ``npm run eval`` (issue 3 items 12–13; seed 000 [0076]–[0078];
DESIGN §7 "Measured, not asserted").

Pure Python, no media decoding, training or browser: the command parses the manifest here, trains
and runs each subject's recogniser itself, then hands per-frame labels back for scoring::

    manifest = parse_manifest("eval.csv")                 # ManifestError lists every problem
    results = []
    for subject in manifest.subjects:                     # subject.uses_canonical: no train rows
        videos = {t.path: FrameLabels(times_s, labels, end_s=duration_s) for t in subject.test_videos}
        images = {t.path: predicted_label for t in subject.test_images}
        results.append(evaluate_subject(subject, videos, images))
    report = build_report(results, manifest)
    json.dump(report_to_json(report), out); print(format_report(report))

Modules: ``labels`` (normalisation, canonical seven), ``manifest`` (CSV parsing and validation),
``intervals`` (frame labels → intervals, manifest rows → ground truth), ``metrics`` (IoU matching,
precision/recall/F1/C-Ratio, confusion), ``report`` (scoring, JSON layout, text table).
"""

from .intervals import Interval, frame_intervals, ground_truth_intervals, interval_iou
from .labels import CANONICAL_LABELS, NEUTRAL, SYNONYMS, is_canonical, normalise_label
from .manifest import (
    COLUMNS,
    IMAGE_EXTENSIONS,
    ROLES,
    VIDEO_EXTENSIONS,
    ImageTest,
    Manifest,
    ManifestError,
    ManifestProblem,
    ManifestRow,
    Subject,
    VideoTest,
    media_kind,
    parse_manifest,
)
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
from .report import (
    REPORT_FORMAT,
    REPORT_VERSION,
    EvaluationReport,
    FrameLabels,
    ImageResult,
    ScopeResult,
    SubjectResult,
    VideoResult,
    build_report,
    evaluate_subject,
    evaluate_video,
    format_report,
    report_to_json,
)

__all__ = [
    "CANONICAL_LABELS", "COLUMNS", "DEFAULT_MIN_IOU", "IMAGE_EXTENSIONS", "NEUTRAL", "REPORT_FORMAT",
    "REPORT_VERSION", "ROLES", "SYNONYMS", "VIDEO_EXTENSIONS", "Confusion", "EvaluationReport", "FrameLabels",
    "ImageResult", "ImageTest", "Interval", "IntervalCounts", "IntervalScores", "Manifest", "ManifestError",
    "ManifestProblem", "ManifestRow", "Match", "ScopeResult", "Subject", "SubjectResult", "VideoResult",
    "VideoTest", "add_counts", "build_report", "confusion_matrix", "count_intervals", "evaluate_subject",
    "evaluate_video", "format_report", "frame_intervals", "ground_truth_intervals", "interval_iou",
    "is_canonical", "macro_scores", "match_intervals", "media_kind", "normalise_label", "parse_manifest",
    "pooled_counts", "report_to_json",
]
