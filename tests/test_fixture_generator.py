"""Self-check of the performers' takes generator (training/fixtures).

Generates jaw_open-only takes of both performers into a temporary folder (the full fixture is
the same code with all six expressions), then runs MediaPipe FaceLandmarker (Python, IMAGE
mode) on their frames: intensities read in order, blinks read as eyeBlink, talking moves the
mouth, the second performer is tracked on every frame. The scripts themselves are checked at
full size without rendering. Run with `-s` to see the measured values.
"""

from __future__ import annotations

import csv
import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mediapipe")
pytest.importorskip("cv2")

from recognition.evaluation.manifest import parse_manifest  # noqa: E402
from training.fixtures import cache, face, media, stills, takes  # noqa: E402
from training.fixtures.expressions import EXPRESSIONS  # noqa: E402
from training.fixtures.performers import FIELD_GAINS, PERFORMERS, load_performer  # noqa: E402
from training.fixtures.rig import FaceRig, HeadPose  # noqa: E402
from training.fixtures.timeline import INTENSITIES, SPEEDS, TAKES, take_scripts  # noqa: E402

if not face.MODEL_PATH.exists():
    pytest.skip("public/models/face_landmarker.task missing: run `npm run setup`", allow_module_level=True)

SEED = 7
FPS = 30
LABELS = ("jaw_open",)
# The blendshape(s) each expression drives on both performers (Hopper's inner brows barely
# move behind her glasses, so brows_up is read on the outer brows).
SIGNATURE = {
    "jaw_open": ["jawOpen"],
    "smile": ["mouthSmileLeft", "mouthSmileRight"],
    "brows_up": ["browOuterUpLeft", "browOuterUpRight"],
    "brows_down": ["browDownLeft", "browDownRight"],
    "mouth_left": ["mouthLeft"],
    "mouth_right": ["mouthRight"],
}
BLINK = ["eyeBlinkLeft", "eyeBlinkRight"]


@pytest.fixture(scope="module")
def generated(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("performers")
    takes.generate(out, seed=SEED, fps=FPS, labels=LABELS)
    return out


@pytest.fixture(scope="module")
def tracker():
    with face.FaceTracker() as t:
        yield t


def score(det, keys: list[str]) -> float:
    return float(np.mean([det.blendshapes[k] for k in keys]))


@pytest.fixture(scope="module")
def measured(generated, tracker) -> dict:
    """Every frame of every take of both performers, tracked: {performer: {take: [Detection | None]}}."""
    out = {}
    for name in PERFORMERS:
        out[name] = {take: [tracker.detect(np.ascontiguousarray(f)) for f in media.read_mp4_frames(generated / name / f"{take}.mp4")]
                     for take in TAKES}
    return out


def frames_in(a: float, b: float) -> range:
    return range(int(np.ceil(a * FPS)), int(np.floor(b * FPS)) + 1)


def manifest(generated: Path, name: str) -> dict:
    return json.loads((generated / name / "manifest.json").read_text())


# ---------------------------------------------------------------- scripts (no rendering)


def test_test_takes_deal_every_intensity_and_speed_once():
    for name in PERFORMERS:
        scripts = take_scripts(SEED, name)
        combos = Counter()
        for take in ("test1", "test2"):
            gt = scripts[take].ground_truth()
            assert Counter(lab for lab, *_ in gt) == {lab: 3 for lab in EXPRESSIONS}
            # Each take holds every intensity of every expression once, half its performances fast.
            assert Counter((lab, peak) for lab, _, _, peak, _ in gt) == {(lab, i): 1 for lab in EXPRESSIONS for i in INTENSITIES}
            assert Counter(speed for *_, speed in gt) == {"normal": 9, "fast": 9}
            combos.update((lab, peak, speed) for lab, _, _, peak, speed in gt)
        assert combos == {(lab, i, s): 1 for lab in EXPRESSIONS for i in INTENSITIES for s in SPEEDS}
        train = scripts["train"].ground_truth()
        assert sorted(lab for lab, *_ in train) == sorted(EXPRESSIONS)
        assert {(peak, speed) for *_, peak, speed in train} == {(1.0, "normal")}
        assert scripts["train"].segments[0].onset_s >= 2.0 and not scripts["train"].talks


def test_takes_fit_the_e2e_budget():
    for name in PERFORMERS:
        d = {k: s.duration_s for k, s in take_scripts(SEED, name).items()}
        assert 40 <= d["test1"] <= 55 and 40 <= d["test2"] <= 55, d
        assert sum(d.values()) <= 101, d


def test_blinks_and_talking_stay_in_the_gaps():
    for name in PERFORMERS:
        for take, s in take_scripts(SEED, name).items():
            busy = [(seg.onset_s, seg.end_s) for seg in s.segments]
            assert s.blinks, take
            gaps = np.diff([b.onset_s for b in s.blinks])
            assert gaps.min() >= 1.0 and gaps.max() <= 8.0, (take, gaps)
            for b in s.blinks:
                assert b.onset_s >= 1.0 and b.end_s <= s.duration_s - 0.5
                assert all(b.end_s <= a or b.onset_s >= e for a, e in busy), (take, b)
            for talk in s.talks:
                assert all(talk.end_s <= a or talk.onset_s >= e for a, e in busy), (take, talk)
                rate = len(talk.syllables) / (talk.end_s - talk.onset_s)
                assert 3.0 <= rate <= 5.0 and max(j for _, j, _ in talk.syllables) < min(INTENSITIES)
            if take != "train":
                assert len(s.talks) == 6


def test_scripts_are_deterministic_and_seeded():
    a, b = take_scripts(SEED, "astronaut"), take_scripts(SEED, "astronaut")
    assert all(a[k].ground_truth() == b[k].ground_truth() and a[k].head == b[k].head and a[k].blinks == b[k].blinks for k in TAKES)
    assert take_scripts(SEED + 1, "astronaut")["test1"].ground_truth() != a["test1"].ground_truth()
    # Each performer and each take has its own script and head motion.
    assert take_scripts(SEED, "hopper")["test1"].ground_truth() != a["test1"].ground_truth()
    assert a["test1"].head != a["test2"].head
    with pytest.raises(ValueError, match="labels must be"):
        take_scripts(SEED, "astronaut", ("frown",))


def test_every_expression_reads_in_intensity_order_on_both_performers(tracker):
    """Rendered without video: neutral < 0.5 < 1.0 on each expression's blendshapes, and jawOpen
    rises at each step."""
    table = {}
    for name in PERFORMERS:
        rig = FaceRig(*load_performer(name), (640, 480), gains=FIELD_GAINS[name])
        neutral = tracker.detect(rig.render({}, HeadPose()))
        for label, keys in SIGNATURE.items():
            vals = [score(neutral, keys)] + [score(tracker.detect(rig.render({label: w}, HeadPose())), keys) for w in INTENSITIES]
            table[f"{name} {label}"] = [round(v, 3) for v in vals]
            assert vals[0] < vals[1] < vals[3], (name, label, vals)
            if label == "jaw_open":
                assert vals[1] < vals[2] < vals[3] and vals[1] > vals[0] + 0.1, (name, vals)
    print("\nneutral, 0.5, 0.75, 1.0:\n" + "\n".join(f"  {k:22s} {v}" for k, v in table.items()))


def test_unknown_names_get_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="unknown performer 'nobody'"):
        load_performer("nobody")
    with pytest.raises(ValueError, match="performers must be among"):
        takes.generate(tmp_path, ("nobody",))
    with pytest.raises(SystemExit):
        takes.main(["--out", str(tmp_path), "--labels", "jaw_open,frown"])


# ---------------------------------------------------------------- generated takes


def test_layout_and_ground_truth_match_the_script(generated):
    for name in PERFORMERS:
        folder = generated / name
        m = manifest(generated, name)
        assert set(m["files"]) == set(takes.outputs(name)) and (folder / "manifest.json").exists()
        for take in TAKES:
            assert (folder / f"{take}.y4m").exists() == (take in takes.Y4M_TAKES.get(name, ())), f"{name}/{take}.y4m"
        scripts = take_scripts(SEED, name, LABELS)
        for take in TAKES:
            with open(folder / f"{take}.csv", newline="") as f:
                rows = list(csv.DictReader(f))
            want = [(lab, f"{s:.3f}", f"{e:.3f}", f"{p:g}", sp) for lab, s, e, p, sp in scripts[take].ground_truth()]
            assert [(r["label"], r["start_s"], r["end_s"], r["intensity"], r["speed"]) for r in rows] == want
            info = m["takes"][take]
            assert info["frames"] == int(round(scripts[take].duration_s * FPS))
            assert info["blinks"] == [[b.onset_s, round(b.end_s, 6)] for b in scripts[take].blinks]
            assert info["talking"] == [[t.onset_s, round(t.end_s, 6)] for t in scripts[take].talks]
            assert media.count_video_frames(folder / f"{take}.mp4") == info["frames"]
    for take in takes.Y4M_TAKES["astronaut"]:
        y4m = media.read_y4m_header(generated / "astronaut" / f"{take}.y4m")
        assert y4m["header"] == "YUV4MPEG2 W640 H480 F30:1 Ip A1:1 C420jpeg"
        assert y4m["frames"] == manifest(generated, "astronaut")["takes"][take]["frames"]


def test_every_frame_is_tracked(measured):
    missing = {f"{n}/{t}": [i for i, d in enumerate(dets) if d is None] for n, by in measured.items() for t, dets in by.items()}
    assert all(not v for v in missing.values()), missing


def test_jaw_open_intensities_in_order_on_held_frames(generated, measured):
    """Median jawOpen over each test performance's held frames (one frame in from each end)."""
    for name in PERFORMERS:
        by_peak: dict[float, list[float]] = {}
        quiet = []
        for take in ("test1", "test2"):
            s = take_scripts(SEED, name, LABELS)[take]
            dets = measured[name][take]
            for seg in s.segments:
                a, b = seg.hold
                by_peak.setdefault(seg.peak, []).append(np.median([score(dets[i], ["jawOpen"]) for i in frames_in(a + 1 / FPS, b - 1 / FPS)]))
            quiet += [score(dets[i], ["jawOpen"]) for i in frames_in(0.2, 1.0)]
        med = {p: float(np.median(v)) for p, v in sorted(by_peak.items())}
        print(f"\n{name}: jawOpen median on held frames by intensity {med}, quiet neutral {np.median(quiet):.3f}")
        assert med[0.5] < med[0.75] < med[1.0] and med[0.5] > np.median(quiet) + 0.1, (name, med)


def test_blinks_read_as_eye_blink(generated, measured):
    for name in PERFORMERS:
        peaks, quiet = [], []
        for take in TAKES:
            s = take_scripts(SEED, name, LABELS)[take]
            dets = measured[name][take]
            quiet += [score(dets[i], BLINK) for i in frames_in(0.2, 1.0)]
            peaks += [max(score(dets[i], BLINK) for i in frames_in(*b.shut)) for b in s.blinks]
        base = float(np.median(quiet))
        print(f"\n{name}: eyeBlink at each blink {np.round(peaks, 2).tolist()}, quiet neutral {base:.3f}")
        # Shut lids read 0.25-0.53 on the full fixture (Hopper's glasses keep hers lower), open 0.04-0.06.
        assert min(peaks) > base + 0.15, (name, peaks, base)


def test_talking_moves_the_mouth_and_stays_neutral(generated, measured):
    for name in PERFORMERS:
        for take in ("test1", "test2"):
            s = take_scripts(SEED, name, LABELS)[take]
            dets = measured[name][take]
            quiet = np.median([score(dets[i], ["jawOpen"]) for i in frames_in(0.2, 1.0)])
            truth = s.ground_truth()
            for talk in s.talks:
                jaw = [score(dets[i], ["jawOpen"]) for i in frames_in(talk.onset_s, talk.end_s)]
                print(f"\n{name}/{take}: talking {talk.onset_s:.2f}-{talk.end_s:.2f} s jawOpen max {max(jaw):.3f}, quiet {quiet:.3f}")
                assert max(jaw) > quiet + 0.03
                assert all(talk.end_s <= a or talk.onset_s >= b for _, a, b, _, _ in truth)


def test_manifests_parse(generated):
    for name in PERFORMERS:
        m = parse_manifest(generated / name / "eval_manifest.csv")
        (subject,) = m.subjects
        assert subject.name == name
        assert {r.path.name for r in subject.train} == {"train.mp4"}
        assert sorted(r.label for r in subject.train) == sorted(("neutral",) + LABELS)
        assert {r.path.name for r in subject.test} == {"test1.mp4", "test2.mp4"} and len(subject.test) == 6
        assert all(r.path.exists() for r in subject.train + subject.test)
    combined = parse_manifest(generated / "eval_manifest.csv")
    assert [s.name for s in combined.subjects] == list(PERFORMERS)
    assert all(r.path.exists() for s in combined.subjects for r in s.train + s.test)


def test_same_seed_same_bytes_and_cached(tmp_path, capsys):
    kw = dict(seed=3, fps=10, size=(320, 240), labels=("smile",))
    a = takes.generate_performer("astronaut", tmp_path / "a", **kw)
    b = takes.generate_performer("astronaut", tmp_path / "b", **kw)
    assert a["files"] == b["files"]
    capsys.readouterr()
    again = takes.generate_performer("astronaut", tmp_path / "a", **kw)
    assert "cached" in capsys.readouterr().out and again == a
    for name, info in a["files"].items():
        assert cache.sha256_file(tmp_path / "a" / name) == info["sha256"]
    other = takes.generate_performer("astronaut", tmp_path / "c", **{**kw, "seed": 4})
    assert other["files"]["test1.csv"] != a["files"]["test1.csv"]


def test_stills(tmp_path):
    paths = stills.generate(tmp_path)
    import cv2

    with face.FaceTracker(num_faces=4) as t:
        no_face = cv2.cvtColor(cv2.imread(str(paths["no_face.png"])), cv2.COLOR_BGR2RGB)
        two = cv2.cvtColor(cv2.imread(str(paths["two_faces.png"])), cv2.COLOR_BGR2RGB)
        assert t.detect_all(no_face) == []
        assert len(t.detect_all(two)) == 2
    assert media.count_video_frames(paths["no_face.mp4"]) == 2 * stills.FPS
