"""EVALUATE: the scoring half of ``npm run eval`` (issue 3 items 12–13, issue 11 item 4; seed 000
[0076]–[0078]; DESIGN §7 "Measured, not asserted").

Pure Python, no media decoding or browser: the command (scripts/eval.mjs) has the browser pipeline
analyse every file the plan names (``run.plan_analyses``: feature blocks, and the canonical network
on every frame where a subject needs it), then ``run.score`` scores each subject with the
recogniser the app would use for it:

- custom (train rows with a non-canonical label): a set trained from its train rows, decoded online;
- canonical (no train rows): the network's probabilities, HMM-smoothed as the app smooths them
  (``canonical``, on the reference in recognition.canonical); ``--canonical faceapi|fer|PATH.onnx``
  (``networks``) picks the network, ``--compare-canonical`` prints one row per network;
- blended (train rows labelled only with canonical expressions, as "Teach Mimic your face"
  records them): the personal set × the network, the app's product of experts, at ``--blend W`` or
  a W fitted by cross-validation on the train rows (``canonical.fit_blend_weight``).

Videos are scored by intervals (precision, recall, F1, C-Ratio at IoU ≥ 0.5), images by accuracy
and a confusion matrix. The pieces, usable alone::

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
precision/recall/F1/C-Ratio, confusion), ``report`` (scoring, JSON layout, text table),
``networks`` (--canonical), ``canonical`` (canonical and blended decoding, the blend weight's fit),
``run`` (the command's back end: plan and score).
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
