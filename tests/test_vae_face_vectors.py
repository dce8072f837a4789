"""The semantic face model's browser vectors (tests/vectors/face_capture.v1.json and
face_landmark_input.v1.json) are what ``python -m training.vae.vectors`` writes now, within each
file's tolerance; and the capture conversion removes rigid head motion exactly where it can."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from training.vae import vectors
from training.vae.capture import CaptureError, canonical_space_vertices
from training.vae.topology import load_topology

pytest.importorskip("onnxruntime")


def _close(got, want, tol, where):
    """Same structure; numbers within abs + rel·|want|; None (NaN) matches None."""
    if isinstance(want, dict):
        assert set(got) == set(want), where
        for k in want:
            _close(got[k], want[k], tol, f"{where}.{k}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), f"{where}: length {len(got)} != {len(want)}"
        a, b = np.asarray(got, dtype=object), np.asarray(want, dtype=object)
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in want):
            a, b = np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64)
            bad = np.abs(a - b) > tol.get("abs", 0) + tol.get("rel", 0) * np.abs(b)
            assert not bad.any(), f"{where}[{int(np.flatnonzero(bad)[0])}]: {a[bad][0]} != {b[bad][0]}"
        else:
            for i, (g, w) in enumerate(zip(got, want)):
                _close(g, w, tol, f"{where}[{i}]")
    elif isinstance(want, float) and not isinstance(want, bool):
        assert abs(got - want) <= tol.get("abs", 0) + tol.get("rel", 0) * abs(want), f"{where}: {got} != {want}"
    else:
        assert got == want, f"{where}: {got!r} != {want!r}"


def test_capture_vectors_are_current():
    stored = json.loads(vectors.CAPTURE_PATH.read_text())
    fresh = json.loads(json.dumps(vectors.capture_vectors()))
    _close(fresh, stored, {"abs": 1e-9, "rel": 1e-9}, "face_capture")  # pure numpy: regeneration is exact
    assert {c["name"] for c in stored["cases"] if "expected_error" in c} >= {"too_few_landmarks", "coincident_landmarks"}


def test_landmark_vectors_match_the_shipped_model():
    stored = json.loads(vectors.LANDMARK_PATH.read_text())
    fresh = json.loads(json.dumps(vectors.landmark_vectors()))
    assert stored["model"]["vae_json_sha256"] == fresh["model"]["vae_json_sha256"], (
        "models/face changed: regenerate with python -m training.vae.vectors")
    tol = stored["tolerance"]
    for kind in ("cases", "blendweight_cases"):
        for got, want in zip(fresh[kind], stored[kind], strict=True):
            _close(got["input"], want["input"], {"abs": 1e-12}, got["name"])
            for key, value in want["expected"].items():
                t = tol["landmark_input"] if key == "landmark_input" else (
                    tol["z"] if key.startswith("z_") else tol["vertices_cm"])
                _close(got["expected"][key], value, t if isinstance(value, list) else {}, f"{got['name']}.{key}")


def test_real_frames_convert_to_a_face_near_the_canonical_mesh():
    doc = json.loads(vectors.CAPTURE_PATH.read_text())
    real = [c for c in doc["cases"] if "expected" in c and not c["name"].startswith("synthetic")]
    assert len(real) == 5
    for case in real:
        e = case["expected"]
        assert e["usable"] and e["stable_rms_cm"] < 0.5 and e["matrix_angle_deg"] < 15, case["name"]
    # the same photo placed five ways: one face (what is left is the landmarker's own noise)
    verts = np.array([np.reshape(c["expected"]["vertices"], (468, 3)) for c in real])
    spread_mm = 10 * np.linalg.norm(verts - verts.mean(axis=0), axis=-1).mean()
    assert spread_mm < 2.0


@pytest.mark.parametrize("seed", range(5))
def test_a_rigidly_posed_mesh_comes_back_exactly(seed):
    """Any rotation (±40°), scale, position and image size: the canonical mesh is recovered."""
    rng = np.random.default_rng(seed)
    canonical = load_topology().vertices
    rot = vectors._rotation(*rng.uniform(-40, 40, 3))
    w, h = int(rng.integers(320, 1920)), int(rng.integers(240, 1080))
    frame = vectors.posed_frame(canonical, rot, rng.uniform(2, 12), (rng.uniform(0.3, 0.7) * w, rng.uniform(0.3, 0.7) * h), w, h)
    r = vectors._convert(frame)
    assert np.abs(r.vertices - canonical).max() < 1e-9
    assert r.stable_rms_cm < 1e-9 and r.matrix_angle_deg < 1e-4 and r.usable  # acos(1 − ε): ~1e-6°


def test_expressions_survive_and_head_motion_does_not():
    """A posed expression gives the same vertices as the unposed one: only the expression remains."""
    neutral, expression, _ = vectors._synthetic_faces()
    frontal = vectors._convert(vectors.posed_frame(expression, np.eye(3), 5.0, (320, 240), 640, 480)).vertices
    turned = vectors._convert(vectors.posed_frame(expression, vectors._rotation(30, -15, 10), 3.0, (900, 200), 1280, 720)).vertices
    assert np.abs(turned - frontal).max() < 1e-9
    rest = vectors._convert(vectors.posed_frame(neutral, np.eye(3), 5.0, (320, 240), 640, 480)).vertices
    chin = 152  # MediaPipe's chin: jaw open 0.7 moves it down by centimetres
    assert frontal[chin, 1] < rest[chin, 1] - 0.5


def test_mirrored_landmarks_are_not_turned_into_a_reflection():
    canonical = load_topology().vertices
    frame = vectors.posed_frame(canonical, np.eye(3), 5.0, (320, 240), 640, 480)
    lm = np.asarray(frame["landmarks_normalized"]).copy()
    lm[:, 0] = 1 - lm[:, 0]  # a mirrored image: a proper fit cannot map it onto the face exactly
    r = canonical_space_vertices(lm, 640, 480, vectors._matrix(frame))
    assert np.linalg.det(r.rotation) == pytest.approx(1.0)
    assert r.stable_rms_cm > 0.1


def test_bad_frames_raise_capture_errors():
    frame = vectors.input_frames()[0][2]
    lm = np.asarray(frame["landmarks_normalized"])
    with pytest.raises(CaptureError, match="at least 468 landmarks"):
        canonical_space_vertices(lm[:100], 640, 480, np.eye(4))
    with pytest.raises(CaptureError, match="4 x 4"):
        canonical_space_vertices(lm, 640, 480, np.eye(3))
    with pytest.raises(CaptureError, match="frame size"):
        canonical_space_vertices(lm, 640, -1, np.eye(4))
    assert not math.isnan(canonical_space_vertices(lm, 640, 480, np.eye(4)).stable_rms_cm)
