"""EVALUATE (recognition.evaluation): manifest parsing, intervals, interval and image metrics, and
the report layout of `npm run eval` (issue 3 item 12; seed 000 [0076]-[0078]; DESIGN §7)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from recognition.evaluation import (
    CANONICAL_LABELS,
    FrameLabels,
    Interval,
    IntervalCounts,
    ManifestError,
    build_report,
    confusion_matrix,
    count_intervals,
    evaluate_subject,
    format_report,
    frame_intervals,
    ground_truth_intervals,
    interval_iou,
    macro_scores,
    match_intervals,
    media_kind,
    normalise_label,
    parse_manifest,
    report_to_json,
)

HEADER = "path,label,role,subject,start_s,end_s\n"


def iv(label: str, a: float, b: float) -> Interval:
    return Interval(label, a, b)


def write_manifest(tmp_path: Path, body: str, files: tuple[str, ...] = ("a.mp4", "b.mp4", "f.png", "g.jpg")) -> Path:
    for name in files:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(b"")
    path = tmp_path / "eval.csv"
    path.write_text(body, encoding="utf-8")
    return path


def problems_of(path: Path) -> list[str]:
    with pytest.raises(ManifestError) as exc:
        parse_manifest(path)
    return [str(p) for p in exc.value.problems]


# ---------------------------------------------------------------- labels


@pytest.mark.parametrize(
    "raw, expected",
    [
        ("happy", "joy"),
        (" Happiness ", "joy"),
        ("ANGRY", "anger"),
        ("sad", "sadness"),
        ("Surprised", "surprise"),
        ("fearful", "fear"),
        ("scared", "fear"),
        ("disgusted", "disgust"),
        ("Neutral", "neutral"),
        ("joy", "joy"),
        ("  Tongue   Out ", "tongue out"),  # custom labels pass through, tidied
        ("wink", "wink"),
        ("happy face", "happy face"),  # only whole-label synonyms are mapped
    ],
)
def test_label_normalisation_and_synonyms(raw: str, expected: str) -> None:
    assert normalise_label(raw) == expected
    assert normalise_label(expected) == expected  # idempotent


def test_canonical_seven() -> None:
    assert CANONICAL_LABELS == ("anger", "disgust", "fear", "joy", "neutral", "sadness", "surprise")


@pytest.mark.parametrize(
    "name, kind",
    [("x.PNG", "image"), ("x.jpeg", "image"), ("x.jpg", "image"), ("x.bmp", "image"), ("x.tif", "image"),
     ("x.TIFF", "image"), ("x.mp4", "video"), ("x.webm", "video"), ("x.MOV", "video"), ("x.avi", "video"),
     ("x.gif", None), ("x", None)],
)
def test_media_kind_by_extension(name: str, kind: str | None) -> None:
    assert media_kind(name) == kind


# ---------------------------------------------------------------- manifest


def test_manifest_parses_resolves_groups_and_flags_canonical(tmp_path: Path) -> None:
    body = HEADER + (
        "a.mp4,Happy,train,alice,0,1.5\n"
        "a.mp4,neutral,train,alice,1.5,3\n"
        "a.mp4,happy,test,alice,5,7\n"
        "sub/c.webm,wink,test,alice,,\n"
        "f.png,Surprised,test,bob,,\n"
        "\n"  # blank lines are ignored
    )
    m = parse_manifest(write_manifest(tmp_path, body, ("a.mp4", "sub/c.webm", "f.png")))
    assert [s.name for s in m.subjects] == ["alice", "bob"]
    alice, bob = m.subjects
    assert not alice.uses_canonical and bob.uses_canonical
    assert alice.train_labels == ("joy", "neutral")
    assert alice.test[1].path == tmp_path / "sub" / "c.webm" and alice.test[1].whole_file
    assert alice.test[0].row == 4  # spreadsheet numbering: header is row 1
    videos = alice.test_videos
    assert [v.path_text for v in videos] == ["a.mp4", "sub/c.webm"]
    assert videos[0].excluded_s == ((0.0, 1.5), (1.5, 3.0))  # training spans of the tested file
    assert bob.test_images[0].label == "surprise"
    assert m.warnings == ()


def test_manifest_header_any_order_extra_columns_and_bom(tmp_path: Path) -> None:
    body = "\ufeffSubject, role ,path,label,end_s,start_s,notes\nalice,test,f.png,joy,,,ok\n"
    m = parse_manifest(write_manifest(tmp_path, body))
    assert m.rows[0].subject == "alice" and m.rows[0].label == "joy"


def test_manifest_missing_column(tmp_path: Path) -> None:
    (problem,) = problems_of(write_manifest(tmp_path, "path,label,role,subject,start_s\nf.png,joy,test,a,\n"))
    assert "row 1" in problem and "missing column(s): end_s" in problem


@pytest.mark.parametrize(
    "row, needle",
    [
        ("f.png,joy,tset,alice,,", "unknown role 'tset'"),
        ("a.mp4,joy,test,alice,zero,1", "start_s is not a number: 'zero'"),
        ("a.mp4,joy,test,alice,0,nan", "end_s must be a finite number"),
        ("a.mp4,joy,test,alice,-1,1", "start_s must be ≥ 0"),
        ("missing.mp4,joy,test,alice,0,1", "missing file 'missing.mp4'"),
        ("a.mp4,joy,test,alice,2,2", "start_s (2) must be less than end_s (2)"),
        ("a.mp4,joy,test,alice,3,2", "start_s (3) must be less than end_s (2)"),
        ("f.png,joy,test,alice,0,1", "an image row cannot have start_s/end_s"),
        ("a.mp4,joy,test,alice,1,", "both be numbers"),
        ("a.mp4,,test,alice,0,1", "empty label"),
        ("a.mp4,joy,test,,0,1", "empty subject"),
        (",joy,test,alice,,", "empty path"),
        ("f.txt,joy,test,alice,,", "unsupported file type '.txt'"),
        ("a.mp4,joy,test,alice,0", "expected 6 fields"),
    ],
)
def test_manifest_row_problems_name_row_and_problem(tmp_path: Path, row: str, needle: str) -> None:
    files = ("a.mp4", "f.png", "f.txt")
    problems = problems_of(write_manifest(tmp_path, HEADER + "f.png,joy,test,alice,,\n" + row + "\n", files))
    assert any(p.startswith("row 3:") and needle in p for p in problems), problems


def test_manifest_collects_all_errors(tmp_path: Path) -> None:
    body = HEADER + (
        "a.mp4,joy,bogus,alice,0,1\n"  # row 2
        "nope.mp4,joy,test,alice,0,1\n"  # row 3
        "a.mp4,joy,test,alice,5,4\n"  # row 4
        "f.png,joy,train,alice,1,2\n"  # row 5
        "a.mp4,joy,test,alice,x,1\n"  # row 6
    )
    problems = problems_of(write_manifest(tmp_path, body))
    assert [p.split(":")[0] for p in problems] == ["row 2", "row 3", "row 4", "row 5", "row 6"]
    with pytest.raises(ManifestError) as exc:
        parse_manifest(tmp_path / "eval.csv")
    assert "5 problem(s)" in str(exc.value)


@pytest.mark.parametrize(
    "rows, needle",
    [
        # two truths at once on one video
        ("a.mp4,joy,test,alice,0,2\na.mp4,wink,test,alice,1,3", "overlaps row 2"),
        # a whole-file truth overlaps every other truth of that file
        ("a.mp4,joy,test,alice,,\na.mp4,wink,test,alice,1,3", "overlaps row 2"),
        # scored on what it was trained on
        ("a.mp4,joy,train,alice,0,2\na.mp4,joy,test,alice,1,3", "overlaps training row 2"),
        ("f.png,joy,train,alice,,\nf.png,joy,test,alice,,", "overlaps training row 2"),
        ("f.png,joy,test,alice,,\nf.png,sadness,test,alice,,", "already a test image in row 2"),
    ],
)
def test_manifest_cross_row_problems(tmp_path: Path, rows: str, needle: str) -> None:
    problems = problems_of(write_manifest(tmp_path, HEADER + rows + "\n"))
    assert any(p.startswith("row 3:") and needle in p for p in problems), problems


def test_manifest_cross_row_allowed_cases(tmp_path: Path) -> None:
    body = HEADER + (
        "a.mp4,joy,train,alice,0,1.5\n"
        "a.mp4,joy,test,alice,1.5,3\n"  # touching, not overlapping: [0, 1.5) and [1.5, 3)
        "a.mp4,joy,test,bob,0,2\n"  # another subject's truth on the same file is its own
        "f.png,joy,test,bob,,\n"
        "f.png,joy,test,carol,,\n"
        "b.mp4,joy,train,dave,0,1\n"
    )
    m = parse_manifest(write_manifest(tmp_path, body))
    assert [s.name for s in m.subjects] == ["alice", "bob", "carol", "dave"]
    assert m.warnings == ("subject 'dave' has no test rows; nothing to score",)


def test_manifest_empty_and_unreadable(tmp_path: Path) -> None:
    assert "empty" in problems_of(write_manifest(tmp_path, ""))[0]
    assert "no rows" in problems_of(write_manifest(tmp_path, HEADER))[0]
    assert "cannot read" in problems_of(tmp_path / "absent.csv")[0]


# ---------------------------------------------------------------- intervals


def test_frame_intervals_from_labels_and_timestamps() -> None:
    t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    labels = ["neutral", "joy", "joy", "Happy", "wink", None, "wink"]
    assert frame_intervals(labels, t) == [iv("joy", 0.1, 0.4), iv("wink", 0.4, 0.5), iv("wink", 0.6, 0.7)]


def test_frame_intervals_end_and_exclusion() -> None:
    t = [0.0, 1.0, 2.0, 3.0, 4.0]
    labels = ["joy"] * 5
    assert frame_intervals(labels, t, end_s=4.5) == [iv("joy", 0.0, 4.5)]
    # training material in the middle of a test video detects nothing and splits the run
    assert frame_intervals(labels, t, end_s=5.0, excluded_s=[(1.0, 3.0)]) == [iv("joy", 0.0, 1.0), iv("joy", 3.0, 5.0)]
    assert frame_intervals([], []) == []


@pytest.mark.parametrize(
    "labels, t, end_s, needle",
    [
        (["joy"], [0.0, 1.0], None, "1 labels but 2 timestamps"),
        (["joy", "joy"], [1.0, 1.0], None, "strictly increase"),
        (["joy", "joy"], [0.0, math.nan], None, "finite"),
        (["joy"], [0.0], None, "single frame needs end_s"),
        (["joy", "joy"], [0.0, 1.0], 1.0, "after the last frame"),
    ],
)
def test_frame_intervals_rejects_bad_input(labels, t, end_s, needle) -> None:
    with pytest.raises(ValueError, match=needle):
        frame_intervals(labels, t, end_s)


def test_ground_truth_intervals_skip_neutral_and_need_duration_for_whole_file(tmp_path: Path) -> None:
    body = HEADER + "a.mp4,wink,test,alice,4,6\na.mp4,neutral,test,alice,1,2\na.mp4,joy,test,alice,0,1\nb.mp4,sad,test,alice,,\n"
    a, b = parse_manifest(write_manifest(tmp_path, body)).subjects[0].test_videos
    assert ground_truth_intervals(a) == [iv("joy", 0.0, 1.0), iv("wink", 4.0, 6.0)]
    assert ground_truth_intervals(b, duration_s=9.0) == [iv("sadness", 0.0, 9.0)]
    with pytest.raises(ValueError, match="duration"):
        ground_truth_intervals(b)


# ---------------------------------------------------------------- interval metrics


@pytest.mark.parametrize(
    "a, b, expected",
    [((0, 10), (0, 10), 1.0), ((0, 10), (5, 15), 5 / 15), ((0, 10), (10, 20), 0.0), ((0, 10), (2, 4), 0.2)],
)
def test_interval_iou(a, b, expected) -> None:
    assert interval_iou(iv("x", *a), iv("x", *b)) == pytest.approx(expected)


# (name, detections, truth, expected per-label (detected, ground_truth, matched), comment)
METRIC_CASES = [
    ("exact overlap", [iv("joy", 1, 3)], [iv("joy", 1, 3)], {"joy": (1, 1, 1)}),
    # IoU 0.49 < 0.5: no match, so one miss and one false positive
    ("iou just below", [iv("joy", 0, 4.9)], [iv("joy", 0, 10)], {"joy": (1, 1, 0)}),
    ("iou exactly 0.5", [iv("joy", 0, 5)], [iv("joy", 0, 10)], {"joy": (1, 1, 1)}),
    ("iou just above", [iv("joy", 0, 5.1)], [iv("joy", 0, 10)], {"joy": (1, 1, 1)}),
    # (0.7 - 0.4) / 0.6 is 0.5 on paper but 0.4999999999999999 in floats; still a match
    ("iou 0.5 in float noise", [iv("joy", 0.0, 0.7 - 0.4)], [iv("joy", 0.0, 0.6)], {"joy": (1, 1, 1)}),
    # a detection spanning two truths reaches IoU 4/9 with each: neither counts
    ("one detection over two gt", [iv("joy", 0, 9)], [iv("joy", 0, 4), iv("joy", 5, 9)], {"joy": (1, 2, 0)}),
    # at exactly 0.5 with both it may take only one (one-to-one); the other truth is missed
    ("one detection, two gt at 0.5", [iv("joy", 0, 4)], [iv("joy", 0, 2), iv("joy", 2, 4)], {"joy": (1, 2, 1)}),
    # split detection: 6 of 10 matches, the 4 s remainder (IoU 0.4) is a false positive
    ("split detections", [iv("joy", 0, 6), iv("joy", 6, 10)], [iv("joy", 0, 10)], {"joy": (2, 1, 1)}),
    # two halves both at exactly 0.5: the truth is matched once, the other half is unmatched
    ("split halves at 0.5", [iv("joy", 0, 5), iv("joy", 5, 10)], [iv("joy", 0, 10)], {"joy": (2, 1, 1)}),
    ("false positives", [iv("joy", 0, 1), iv("joy", 5, 6), iv("wink", 8, 9)], [iv("joy", 0, 1)],
     {"joy": (2, 1, 1), "wink": (1, 0, 0)}),
    ("label mismatch", [iv("wink", 0, 2)], [iv("joy", 0, 2)], {"joy": (0, 1, 0), "wink": (1, 0, 0)}),
    ("nothing detected", [], [iv("joy", 0, 2)], {"joy": (0, 1, 0)}),
    ("nothing at all", [], [], {}),
]


@pytest.mark.parametrize("name, detected, truth, expected", METRIC_CASES, ids=[c[0] for c in METRIC_CASES])
def test_interval_counts(name, detected, truth, expected) -> None:
    counts = count_intervals(detected, truth)
    assert {k: (c.detected, c.ground_truth, c.matched) for k, c in counts.items()} == expected


def test_matching_is_greedy_by_iou_and_one_to_one() -> None:
    # truth [0, 10) could go to either detection; the better IoU (0.8) wins, the other is unmatched
    detected = [iv("joy", 0, 6), iv("joy", 1, 9)]
    truth = [iv("joy", 0, 10)]
    (m,) = match_intervals(detected, truth)
    assert (m.detected, m.truth, m.iou) == (1, 0, pytest.approx(0.8))
    assert match_intervals(detected, truth, min_iou=0.9) == []


@pytest.mark.parametrize(
    "counts, expected",
    [
        # D, G, M → precision, recall, F1, C-Ratio
        ((10, 10, 9), (0.9, 0.9, 0.9, 0.1)),
        ((2, 1, 1), (0.5, 1.0, 2 / 3, 1.0)),  # split detection: C-Ratio counts the leftover piece
        ((3, 4, 0), (0.0, 0.0, 0.0, 0.75)),
        ((0, 2, 0), (None, 0.0, 0.0, 0.0)),  # nothing detected: precision undefined, F1 a plain 0
        ((2, 0, 0), (0.0, None, 0.0, None)),  # only false alarms: recall and C-Ratio undefined
        ((0, 0, 0), (None, None, None, None)),
    ],
)
def test_scores_and_empty_cases(counts, expected) -> None:
    s = IntervalCounts(*counts).scores()
    for got, want in zip((s.precision, s.recall, s.f1, s.c_ratio), expected):
        assert got is None if want is None else got == pytest.approx(want)


def test_macro_averages_defined_values_only() -> None:
    per_label = {"joy": IntervalCounts(2, 2, 2), "wink": IntervalCounts(0, 2, 0), "smirk": IntervalCounts(1, 0, 0)}
    m = macro_scores(per_label)
    assert m.precision == pytest.approx((1.0 + 0.0) / 2)  # wink has no detections
    assert m.recall == pytest.approx((1.0 + 0.0) / 2)  # smirk has no truth
    assert m.f1 == pytest.approx((1.0 + 0.0 + 0.0) / 3)
    assert m.c_ratio == pytest.approx((0.0 + 0.0) / 2)
    assert macro_scores({}).precision is None


# ---------------------------------------------------------------- confusion


def test_confusion_matrix_sorted_with_neutral_and_no_prediction() -> None:
    c = confusion_matrix(["happy", "joy", "sad", "wink", "sadness"], ["joy", "sadness", "sad", None, "joy"])
    assert c.labels == ("joy", "neutral", "sadness", "wink")
    assert c.matrix == ((1, 0, 1, 0), (0, 0, 0, 0), (1, 0, 1, 0), (0, 0, 0, 0))
    assert c.no_prediction == {"wink": 1}
    assert (c.correct, c.total, c.accuracy) == (2, 5, pytest.approx(0.4))
    both = c + confusion_matrix(["anger"], ["anger"])
    assert both.labels == ("anger", "joy", "neutral", "sadness", "wink")
    assert both.matrix[0] == (1, 0, 0, 0, 0) and both.matrix[1] == (0, 1, 0, 1, 0) and both.total == 6
    assert confusion_matrix([], []).accuracy is None
    with pytest.raises(ValueError):
        confusion_matrix(["joy"], [])


# ---------------------------------------------------------------- report


def _two_subject_report(tmp_path: Path):
    body = HEADER + (
        "a.mp4,joy,train,alice,0,1.5\n"
        "a.mp4,neutral,train,alice,1.5,3\n"
        "a.mp4,joy,test,alice,4,6\n"
        "a.mp4,wink,test,alice,7,8\n"
        "f.png,sad,test,bob,,\n"
        "g.jpg,joy,test,bob,,\n"
        "b.mp4,joy,test,bob,1,2\n"
    )
    m = parse_manifest(write_manifest(tmp_path, body))
    alice, bob = m.subjects
    times = [i * 0.5 for i in range(20)]  # 0 .. 9.5 s, 2 fps
    labels = ["joy"] * 3 + ["neutral"] * 5 + ["joy"] * 4 + ["neutral"] * 2 + ["wink"] * 2 + ["neutral"] * 4
    alice_res = evaluate_subject(alice, {alice.test_videos[0].path: FrameLabels(times, labels, end_s=10.0)}, {})
    bob_res = evaluate_subject(
        bob,
        {"b.mp4": FrameLabels([0.0, 1.0, 2.0], ["neutral", "joy", "neutral"], end_s=3.0)},
        {"f.png": "sadness", "g.jpg": None},
    )
    return m, build_report([alice_res, bob_res], m)


def test_subject_scores_skip_training_span(tmp_path: Path) -> None:
    _, report = _two_subject_report(tmp_path)
    alice = report.per_subject[0]
    # the joy at 0-1.5 s is alice's own training material, so it is neither a hit nor a false alarm
    assert [(d.label, d.start_s, d.end_s) for d in alice.videos[0].detected] == [("joy", 4.0, 6.0), ("wink", 7.0, 8.0)]
    assert alice.scope.per_label == {"joy": IntervalCounts(1, 1, 1), "wink": IntervalCounts(1, 1, 1)}
    assert alice.scope.confusion is None and alice.recogniser == "custom"
    assert report.per_subject[1].recogniser == "canonical"


def test_report_json_layout(tmp_path: Path) -> None:
    _, report = _two_subject_report(tmp_path)
    data = json.loads(json.dumps(report_to_json(report), allow_nan=False))
    assert data["format"] == "mimic.evaluation" and data["version"] == 1 and data["min_iou"] == 0.5
    scope_keys = {"videos", "images", "accuracy", "confusion", "per_label", "macro", "pooled"}
    assert set(data["overall"]) == scope_keys | {"subjects", "across_subjects"}
    assert list(data["per_subject"]) == ["alice", "bob"]
    for s in data["per_subject"].values():
        assert set(s) == scope_keys | {"recogniser", "train_labels", "predictions"}
        assert set(s["macro"]) == {"precision", "recall", "f1", "c_ratio"}
    alice, bob = data["per_subject"]["alice"], data["per_subject"]["bob"]
    assert set(alice["per_label"]["joy"]) == {"precision", "recall", "f1", "c_ratio", "detected", "ground_truth", "matched"}
    assert alice["accuracy"] is None and alice["confusion"] is None
    assert bob["accuracy"] == 0.5 and bob["confusion"]["labels"] == ["joy", "neutral", "sadness"]
    assert bob["confusion"]["no_prediction"] == {"joy": 1}
    video = alice["predictions"]["videos"][0]
    assert set(video) == {"path", "end_s", "excluded_s", "frames", "detected", "ground_truth"}
    assert len(video["frames"]["time_s"]) == len(video["frames"]["label"]) == 20
    assert video["detected"][0] == {"label": "joy", "start_s": 4.0, "end_s": 6.0, "matched": 0, "iou": 1.0}
    assert bob["predictions"]["images"] == [
        {"path": "f.png", "label": "sadness", "predicted": "sadness"},
        {"path": "g.jpg", "label": "joy", "predicted": None},
    ]
    overall = data["overall"]
    assert overall["subjects"] == 2 and overall["videos"] == 2 and overall["images"] == 2
    assert overall["per_label"]["joy"]["detected"] == 2 and overall["per_label"]["joy"]["matched"] == 2
    assert overall["macro"] == {"precision": 1.0, "recall": 1.0, "f1": 1.0, "c_ratio": 0.0}
    assert overall["accuracy"] == 0.5
    assert overall["across_subjects"]["f1"] == {"mean": 1.0, "std": 0.0, "subjects": 2}


def test_missing_prediction_is_named(tmp_path: Path) -> None:
    m, _ = _two_subject_report(tmp_path)
    with pytest.raises(ValueError, match="'f.png'"):
        evaluate_subject(m.subjects[1], {"b.mp4": FrameLabels([0.0, 1.0], ["joy", "joy"])}, {"g.jpg": "joy"})


def test_empty_report_has_nulls_not_crashes() -> None:
    data = report_to_json(build_report([]))
    assert data["overall"]["macro"] == {"precision": None, "recall": None, "f1": None, "c_ratio": None}
    assert data["overall"]["accuracy"] is None and data["per_subject"] == {}
    assert "Overall (0 subject(s)" in format_report(build_report([]))


def test_format_report_table(tmp_path: Path) -> None:
    _, report = _two_subject_report(tmp_path)
    text = format_report(report)
    assert "Subject alice (custom set: joy, neutral)" in text
    assert "Subject bob (canonical recogniser)" in text
    assert "images: accuracy 0.50 (1/2)" in text
    assert "truth \\ predicted" in text and "no face" in text
    joy_line = next(line for line in text.splitlines() if line.strip().startswith("joy ") and "1.00" in line)
    assert joy_line.split()[1:5] == ["1.00", "1.00", "1.00", "0.00"]
    assert "across subjects (macro, mean ± std)" in text
