"""The canonical-expression fixtures (training/fixtures/canonical.py): the faces move the way their
labels' prompts say, as MediaPipe's own blendshapes read them; the calibration take follows the
app's calibration; the two manifests give the subjects the eval scores canonically and blended.

Run with ``-s`` to see the measured rises.
"""

from __future__ import annotations

import re

import pytest

pytest.importorskip("mediapipe")
pytest.importorskip("cv2")

from recognition.evaluation.manifest import parse_manifest  # noqa: E402
from recognition.evaluation.run import subject_kind  # noqa: E402
from training.fixtures import canonical as C  # noqa: E402
from training.fixtures import face  # noqa: E402
from training.fixtures.performers import FIELD_GAINS  # noqa: E402

if not face.MODEL_PATH.exists():
    pytest.skip("public/models/face_landmarker.task missing: run `npm run setup`", allow_module_level=True)

CALIBRATION_TS = face.ROOT / "web" / "src" / "expressions" / "calibration.ts"

# The blendshapes that stand for each prompt (web/src/expressions/calibration.ts CALIBRATION_STEPS).
# A warp cannot wrinkle a nose, and MediaPipe reads hardly any mouthFrown from dropped corners, so
# those count only alongside what the warp can show.
PROMPT_BLENDSHAPES = {
    "joy": ["mouthSmileLeft", "mouthSmileRight"],
    "surprise": ["jawOpen", "browInnerUp", "browOuterUpLeft", "browOuterUpRight"],
    "anger": ["browDownLeft", "browDownRight", "mouthPressLeft", "mouthPressRight"],
    "sadness": ["browInnerUp", "mouthFrownLeft", "mouthFrownRight", "mouthShrugLower"],
    "disgust": ["noseSneerLeft", "noseSneerRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft", "browDownRight"],
    "fear": ["eyeWideLeft", "eyeWideRight", "mouthStretchLeft", "mouthStretchRight", "browInnerUp"],
}
# Grace Hopper's disgust reads weakest (brows ~0.10: her upper lip's lift does not register).
MIN_RISE = 0.08


@pytest.fixture(scope="module")
def tracker():
    with face.FaceTracker() as t:
        yield t


@pytest.mark.parametrize("performer", C.DEFAULT_PERFORMERS)
def test_each_expression_moves_what_its_prompt_names(performer, tracker) -> None:
    p = C.load_performers([performer])[0]
    rig = C.CanonicalRig(p.photo, p.landmarks, unsmile=C.REST_UNSMILE.get(performer, 0.0), gains=FIELD_GAINS.get(performer))
    neutral = tracker.detect(rig.render({}, C.POSES[0])).blendshapes
    for label, keys in PROMPT_BLENDSHAPES.items():
        rises = []
        for intensity in (0.5, 1.0):
            det = tracker.detect(rig.render({label: intensity}, C.POSES[0]))
            assert det is not None, f"{performer} {label} {intensity}: no face found"
            rises.append(max(det.blendshapes[k] - neutral[k] for k in keys))
        print(f"{performer} {label}: rise {rises[0]:.2f} at 0.5, {rises[1]:.2f} at 1.0")
        assert rises[1] >= MIN_RISE, f"{performer} {label}: {keys} rise only {rises[1]:.2f} over the relaxed neutral"
        assert rises[1] > rises[0], f"{performer} {label}: full intensity moves no more than half"
    # Every pose of every still still shows a face.
    for pose in C.POSES:
        assert tracker.detect(rig.render({"surprise": 1.0}, pose)) is not None


def test_the_calibration_take_follows_the_app() -> None:
    ts = CALIBRATION_TS.read_text()
    order = re.findall(r"\{ label: '(\w+)', prompt:", ts)
    assert tuple(order) == C.CALIBRATION_ORDER
    assert f"CALIBRATION_PROMPT_MS = {round(C.PROMPT_S * 1000)};" in ts and f"CALIBRATION_TAKE_MS = {round(C.TAKE_S * 1000)};" in ts
    steps, total = C.calibration_timeline()
    assert [s[0] for s in steps] == list(C.CALIBRATION_ORDER) and total == pytest.approx(7 * (C.PROMPT_S + C.TAKE_S))
    # During each take the face holds its expression alone, at full intensity.
    for label, start, end in steps:
        for t in (start + 0.01, (start + end) / 2, end - 0.01):
            assert C.calibration_mix(t) == ({} if label == "neutral" else {label: 1.0})


def test_the_manifests_give_canonical_and_blended_subjects(tmp_path) -> None:
    # The rows the generator writes, checked against stand-in files (rendering is the test above).
    names = C.outputs(("astronaut",))
    for n in names:
        (tmp_path / n).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / n).touch()
    for name, rows in (("canonical_manifest.csv", C.test_rows("astronaut", "astronaut")),
                       ("calibration_manifest.csv", C.calibration_rows("astronaut", "me") + C.test_rows("astronaut", "me"))):
        (tmp_path / name).write_text(",".join(C.HEADER) + "\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")
    canonical = parse_manifest(tmp_path / "canonical_manifest.csv")
    (subject,) = canonical.subjects
    assert subject_kind(subject) == "canonical"
    assert len(subject.test_images) == 3 + 6 * 3 * 3 and len(subject.test_videos) == 1
    assert [r.label for r in subject.test_videos[0].rows] == [s.label for s in C.clip_segments()]
    (me,) = parse_manifest(tmp_path / "calibration_manifest.csv").subjects
    assert subject_kind(me) == "blended" and me.train_labels == tuple(sorted(C.CANONICAL))
