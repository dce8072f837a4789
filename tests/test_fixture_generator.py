"""Self-check of the recorded-performance generator (training/fixtures).

Generates the short clip into a temporary folder, then runs MediaPipe FaceLandmarker (Python,
IMAGE mode) on sampled frames and checks that every scripted expression moves the blendshape
it is meant to, against the neutral frames of the same clip. Run with `-s` to see the
measured values.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mediapipe")
pytest.importorskip("cv2")

from training.fixtures import face, media, performance, stills  # noqa: E402
from training.fixtures.timeline import build_script  # noqa: E402

if not face.MODEL_PATH.exists():
    pytest.skip("public/models/face_landmarker.task missing: run `npm run setup`", allow_module_level=True)

SEED = 7
FPS = 30

# (label, blendshapes averaged, min rise over neutral, min absolute value)
EXPECT = [
    ("jaw_open", ["jawOpen"], 0.25, 0.3),
    ("smile", ["mouthSmileLeft", "mouthSmileRight"], 0.04, 0.9),
    ("brows_up", ["browInnerUp"], 0.25, 0.3),
    ("brows_up", ["browOuterUpLeft", "browOuterUpRight"], 0.15, 0.2),
    ("brows_down", ["browDownLeft", "browDownRight"], 0.08, 0.15),
    ("mouth_left", ["mouthLeft"], 0.1, 0.1),
    ("mouth_right", ["mouthRight"], 0.1, 0.1),
]
REPORT_KEYS = ["jawOpen", "mouthSmileLeft", "mouthSmileRight", "browInnerUp", "browOuterUpLeft",
               "browOuterUpRight", "browDownLeft", "browDownRight", "mouthLeft", "mouthRight"]


@pytest.fixture(scope="module")
def clip(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("performance")
    performance.generate(out, seed=SEED, fps=FPS, repeats=1)
    return out


@pytest.fixture(scope="module")
def tracker():
    with face.FaceTracker() as t:
        yield t


def read_truth(out: Path) -> list[tuple[str, float, float]]:
    with open(out / "ground_truth.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return [(r["label"], float(r["start_s"]), float(r["end_s"])) for r in rows]


@pytest.fixture(scope="module")
def measured(clip, tracker) -> dict:
    """Blendshapes per sampled frame: hold frames of each interval, neutral gap frames, and a
    regular sweep of every 10th frame for face presence."""
    info = media.read_y4m_header(clip / "performance.y4m")
    truth = read_truth(clip)
    samples: dict[int, str] = {}
    for label, start, end in truth:
        # Middle of the hold: clear of the eases on both sides.
        for frac in (0.35, 0.5, 0.65):
            samples[int(round((start + frac * (end - start)) * FPS))] = label
    edges = [0.0] + [t for _, s, e in truth for t in (s, e)] + [info["frames"] / FPS]
    for a, b in zip(edges[0::2], edges[1::2]):
        # Gaps run from one interval's end to the next one's start; their middle is neutral.
        if b - a > 0.6:
            samples[int(round((a + b) / 2 * FPS))] = "neutral"
    for i in range(0, info["frames"], 10):
        samples.setdefault(i, "sweep")
    results: dict[str, list[dict]] = {}
    missing = []
    for i in sorted(samples):
        det = tracker.detect(media.read_y4m_frame(clip / "performance.y4m", i, info))
        if det is None:
            missing.append(i)
            continue
        results.setdefault(samples[i], []).append(det.blendshapes)
    return {"by_label": results, "missing": missing, "info": info, "truth": truth}


def mean_of(rows: list[dict], keys: list[str]) -> float:
    return float(np.mean([[r[k] for k in keys] for r in rows]))


def test_face_found_in_every_sampled_frame(measured):
    assert measured["missing"] == []


def test_expressions_drive_their_blendshapes(measured):
    by = measured["by_label"]
    table = {lab: {k: round(mean_of(rows, [k]), 3) for k in REPORT_KEYS} for lab, rows in by.items() if lab != "sweep"}
    print("\nmeasured blendshapes (mean over sampled frames):\n" + json.dumps(table, indent=1))
    neutral = by["neutral"]
    for label, keys, rise, floor in EXPECT:
        got, base = mean_of(by[label], keys), mean_of(neutral, keys)
        assert got >= floor and got >= base + rise, f"{label}: {keys} = {got:.3f}, neutral {base:.3f}"


def test_mouth_direction_matches_mediapipe(measured):
    # Performer's left (image-right in the unmirrored clip) must read as mouthLeft.
    by = measured["by_label"]
    assert mean_of(by["mouth_left"], ["mouthLeft"]) > mean_of(by["mouth_left"], ["mouthRight"]) + 0.1
    assert mean_of(by["mouth_right"], ["mouthRight"]) > mean_of(by["mouth_right"], ["mouthLeft"]) + 0.1


def test_y4m_header_and_frame_count(clip):
    info = media.read_y4m_header(clip / "performance.y4m")
    assert info["header"] == "YUV4MPEG2 W640 H480 F30:1 Ip A1:1 C420jpeg"
    manifest = json.loads((clip / "manifest.json").read_text())
    script = build_script(SEED, 1)
    assert info["frames"] == manifest["frame_count"] == int(round(script.duration_s * FPS))


def test_mp4_decodes_to_same_frame_count(clip):
    frames = media.count_video_frames(clip / "performance.mp4")
    assert frames == media.read_y4m_header(clip / "performance.y4m")["frames"]


def test_ground_truth_intervals(clip, measured):
    truth = measured["truth"]
    duration = measured["info"]["frames"] / FPS
    assert {lab for lab, _, _ in truth} == {"jaw_open", "smile", "brows_up", "brows_down", "mouth_left", "mouth_right"}
    prev_end = 0.0
    for _, start, end in truth:
        assert prev_end <= start < end <= duration
        prev_end = end


def test_manifest_hashes_and_cache(clip, capsys):
    manifest = json.loads((clip / "manifest.json").read_text())
    for name, info in manifest["files"].items():
        assert (clip / name).stat().st_size == info["bytes"]
    assert manifest["files"]["ground_truth.csv"]["sha256"] == performance._sha256(clip / "ground_truth.csv")
    again = performance.generate(clip, seed=SEED, fps=FPS, repeats=1)
    assert "cached" in capsys.readouterr().out
    assert again["files"] == manifest["files"]


def test_script_is_deterministic():
    a, b = build_script(SEED, 3), build_script(SEED, 3)
    assert a.ground_truth() == b.ground_truth() and a.head == b.head
    assert build_script(SEED + 1, 3).ground_truth() != a.ground_truth()
    counts = {}
    for lab, _, _ in a.ground_truth():
        counts[lab] = counts.get(lab, 0) + 1
    assert set(counts.values()) == {3}


def test_stills(tmp_path):
    paths = stills.generate(tmp_path)
    import cv2

    with face.FaceTracker(num_faces=4) as t:
        no_face = cv2.cvtColor(cv2.imread(str(paths["no_face.png"])), cv2.COLOR_BGR2RGB)
        two = cv2.cvtColor(cv2.imread(str(paths["two_faces.png"])), cv2.COLOR_BGR2RGB)
        assert t.detect_all(no_face) == []
        assert len(t.detect_all(two)) == 2
    assert media.count_video_frames(paths["no_face.mp4"]) == 2 * stills.FPS
