"""Shared Python/TypeScript test vectors of the semantic face model's browser side.

    python -m training.vae.vectors          # writes both files below (after python -m training.vae.ship)

tests/vectors/face_capture.v1.json
    ``capture.canonical_space_vertices``: FaceLandmarker frames (landmarks, image size, column-major
    matrix) → the 468 canonical-space vertices the browser uploads, with the fit's s, R, t and checks;
    plus frames it must refuse (``expected_error``: a phrase of the message).
tests/vectors/face_landmark_input.v1.json
    ``cases``: landmarks → the landmark model's 936 inputs (``normalize_landmarks(points[:468, :2] ·
    (w, h), y_down=True)``), z_exp from landmark_model.onnx, z_id from identity_encoder.onnx (of the
    frame's own canonical-space vertices for the real frames — the "use my face" path — or of the
    reference mesh), and the decoder's vertices; ``blendweight_cases``: blendweights → z_exp
    (expression_encoder.onnx), the decoded vertices and the linear baseline's (linear.bin) mesh.
    Model outputs come from onnxruntime on CPU with models/face/ (its vae.json sha256 is recorded).

Inputs: the real frames of tests/vectors/face_capture_frames.json (``python -m training.vae.capture
--record``, MediaPipe on a photo) and synthetic faces posed with known rotations, so regeneration
needs no MediaPipe. Floats are rounded to 10 significant digits. tests/test_vae_face_vectors.py
regenerates both files and compares them within each file's tolerance.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from common.blendshapes import BLENDSHAPE_INDEX, BLENDSHAPE_NAMES

from .blendweights import STABLE_VERTICES
from .capture import (
    FRAMES_PATH,
    MAX_MATRIX_ANGLE_DEG,
    MAX_STABLE_RMS_CM,
    CaptureError,
    canonical_space_vertices,
)
from .landmarks import normalize_landmarks
from .topology import load_topology

ROOT = Path(__file__).resolve().parents[2]
MODEL_DIR = ROOT / "models" / "face"
CAPTURE_PATH = ROOT / "tests" / "vectors" / "face_capture.v1.json"
LANDMARK_PATH = ROOT / "tests" / "vectors" / "face_landmark_input.v1.json"
GENERATOR = "python -m training.vae.vectors"
# JS computes in float64 like numpy; the vertices may come back as float32 (≈1e-6 cm at 15 cm).
CAPTURE_TOLERANCE = {"abs": 1e-4, "rel": 1e-6}
# onnxruntime-web's WASM kernels sum in another order than onnxruntime's CPU ones (float32 both).
MODEL_TOLERANCE = {"landmark_input": {"abs": 1e-5}, "z": {"abs": 1e-3}, "vertices_cm": {"abs": 1e-3}}


def _round(x):
    if isinstance(x, dict):
        return {k: _round(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_round(v) for v in x]
    if isinstance(x, np.ndarray):
        return _round(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(f"{float(x):.10g}")
    return x


def _rotation(yaw_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    y, p, r = (math.radians(a) for a in (yaw_deg, pitch_deg, roll_deg))
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    rx = np.array([[1, 0, 0], [0, math.cos(p), -math.sin(p)], [0, math.sin(p), math.cos(p)]])
    rz = np.array([[math.cos(r), -math.sin(r), 0], [math.sin(r), math.cos(r), 0], [0, 0, 1]])
    return ry @ rx @ rz


def posed_frame(mesh: np.ndarray, rot: np.ndarray, px_per_cm: float, centre_px, width: int, height: int) -> dict:
    """A mesh (468, 3) cm posed in an image as FaceLandmarker would report it (orthographic), 478 points."""
    p = px_per_cm * mesh @ rot.T
    p = p - p.mean(axis=0) + np.array([centre_px[0], -centre_px[1], 0.0])
    lm = p / np.array([width, -height, -width])  # inverse of capture.image_points
    iris = np.repeat(lm[[468 - 1]], 10, axis=0)  # the 10 iris points: unused by the conversion
    matrix = np.eye(4)
    matrix[:3, :3] = rot
    matrix[:3, 3] = [0.0, 0.0, -60.0]
    return {"landmarks_normalized": np.vstack([lm, iris]), "image_width_px": width, "image_height_px": height,
            "matrix_column_major": matrix.T.ravel()}


def _synthetic_faces() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A synthetic identity's neutral and an expression (jaw open, smile) of it; and its blendweights."""
    from .synthetic import apply_rig, sample_identities

    neutrals, _ = sample_identities(1, np.random.default_rng(20261214))
    w = np.zeros(len(BLENDSHAPE_NAMES))
    w[BLENDSHAPE_INDEX["jawOpen"]] = 0.7
    w[BLENDSHAPE_INDEX["mouthSmileLeft"]] = w[BLENDSHAPE_INDEX["mouthSmileRight"]] = 0.5
    return neutrals[0], apply_rig(neutrals[0], w), w


def input_frames() -> list[tuple[str, str, dict]]:
    """(name, description, frame) for every convertible input frame of both vector files."""
    real = json.loads(FRAMES_PATH.read_text())["frames"]
    out = [(f["name"], f"MediaPipe on the test photo ({f['name']}, {f['image_width_px']}x{f['image_height_px']})", f)
           for f in real]
    canonical = load_topology().vertices
    neutral, expression, _ = _synthetic_faces()
    out.append(("synthetic_canonical_posed", "the canonical mesh itself, yaw 25° pitch −10° roll 8°, 6 px/cm, "
                "orthographic: must come back exactly",
                posed_frame(canonical, _rotation(25, -10, 8), 6.0, (400, 260), 800, 600)))
    out.append(("synthetic_expression_posed",
                "a synthetic identity with jaw open 0.7 and a smile, yaw −15° roll −5°",
                posed_frame(expression, _rotation(-15, 0, -5), 4.5, (700, 380), 1280, 720)))
    out.append(("synthetic_neutral_frontal", "the same identity's neutral, frontal, 640x480",
                posed_frame(neutral, np.eye(3), 5.0, (320, 250), 640, 480)))
    return out


def _matrix(frame: dict) -> np.ndarray:
    return np.reshape(np.asarray(frame["matrix_column_major"], dtype=np.float64), (4, 4)).T


def _convert(frame: dict):
    return canonical_space_vertices(frame["landmarks_normalized"], frame["image_width_px"],
                                    frame["image_height_px"], _matrix(frame))


def _frame_input(frame: dict) -> dict:
    return {"landmarks_normalized": np.asarray(frame["landmarks_normalized"]).ravel(),
            "image_width_px": frame["image_width_px"], "image_height_px": frame["image_height_px"],
            "matrix_column_major": np.asarray(frame["matrix_column_major"])}


def capture_vectors() -> dict:
    """The face_capture.v1.json document."""
    cases = []
    for name, desc, frame in input_frames():
        r = _convert(frame)
        cases.append({"name": name, "description": desc, "input": _frame_input(frame),
                      "expected": {"vertices": r.vertices.ravel(), "scale": r.scale,
                                   "rotation_row_major": r.rotation.ravel(), "translation_cm": r.translation,
                                   "stable_rms_cm": r.stable_rms_cm, "matrix_angle_deg": r.matrix_angle_deg,
                                   "usable": r.usable}})
    base = input_frames()[0][2]
    lm = np.asarray(base["landmarks_normalized"])
    with_nan = lm.copy()
    with_nan[1, 1] = np.nan
    bad = [
        ("too_few_landmarks", "400 points: not a face mesh", {**base, "landmarks_normalized": lm[:400]},
         "at least 468 landmarks"),
        ("coincident_landmarks", "every landmark at one point", {**base, "landmarks_normalized": np.full_like(lm, 0.5)},
         "coincide"),
        ("nan_landmark", "a NaN coordinate", {**base, "landmarks_normalized": with_nan},
         "finite"),
        ("zero_width", "image width 0", {**base, "image_width_px": 0}, "frame size"),
        ("zero_matrix", "a matrix of zeros (no rotation)", {**base, "matrix_column_major": np.zeros(16)},
         "no usable rotation"),
    ]
    for name, desc, frame, phrase in bad:
        try:
            _convert(frame)
        except CaptureError as exc:
            assert phrase in str(exc), (name, str(exc))
        else:
            raise AssertionError(f"{name} was converted")
        inp = _frame_input(frame)
        inp["landmarks_normalized"] = [None if not np.isfinite(v) else v for v in inp["landmarks_normalized"].tolist()]
        cases.append({"name": name, "description": desc, "input": inp, "expected_error": phrase})
    return _round({
        "format": "mimic.face-capture-vectors", "version": 1, "generator": GENERATOR,
        "reference": "training/vae/capture.py canonical_space_vertices (method in its docstring)",
        "tolerance": CAPTURE_TOLERANCE,
        "notes": "landmarks_normalized: 478 x [x, y, z] flattened; matrix_column_major: FaceLandmarker's Matrix.data; "
                 "null in an input stands for NaN; vertices: 468 x [x, y, z] cm flattened; rotation_row_major: R of "
                 "v = s·R·p + t with p = (x·w, −y·h, −z·w); canonical mesh: public/models/canonical_face_mesh.json",
        "stable_vertices": list(STABLE_VERTICES),
        "limits": {"max_stable_rms_cm": MAX_STABLE_RMS_CM, "max_matrix_angle_deg": MAX_MATRIX_ANGLE_DEG},
        "cases": cases,
    })


class _Onnx:
    """The shipped graphs in onnxruntime (CPU)."""

    def __init__(self, folder: Path = MODEL_DIR):
        import onnxruntime as ort

        self.meta = json.loads((folder / "vae.json").read_text())
        self.sha = hashlib.sha256((folder / "vae.json").read_bytes()).hexdigest()
        self.sessions = {name: ort.InferenceSession(str(folder / m["file"]), providers=["CPUExecutionProvider"])
                         for name, m in self.meta["models"].items()}
        lin = self.meta["linear"]
        self.linear = np.frombuffer((folder / lin["file"]).read_bytes(), dtype="<f4").reshape(lin["shape"])
        self.reference = np.asarray(self.meta["reference"], dtype=np.float32)

    def run(self, name: str, **feeds) -> np.ndarray:
        return self.sessions[name].run(None, {k: np.asarray(v, dtype=np.float32)[None] for k, v in feeds.items()})[0][0]


def landmark_input(frame: dict) -> np.ndarray:
    """The landmark model's 936 inputs for one frame (pixels, y down → normalised, y up)."""
    lm = np.asarray(frame["landmarks_normalized"], dtype=np.float64)[:468, :2]
    px = lm * np.array([frame["image_width_px"], frame["image_height_px"]])
    return normalize_landmarks(px, y_down=True).reshape(-1)


def landmark_vectors(onnx: _Onnx | None = None) -> dict:
    """The face_landmark_input.v1.json document."""
    onnx = onnx or _Onnx()
    cases = []
    for name, desc, frame in input_frames():
        x = landmark_input(frame)
        z_exp = onnx.run("landmark_model", landmarks=x)
        real = not name.startswith("synthetic")
        neutral = _convert(frame).vertices.ravel() if real else onnx.reference
        z_id = onnx.run("identity_encoder", neutral=neutral)
        verts = onnx.run("decoder", z_id=z_id, z_exp=z_exp)
        cases.append({"name": name, "description": desc,
                      "input": {k: v for k, v in _frame_input(frame).items() if k != "matrix_column_major"},
                      "expected": {"landmark_input": x, "z_exp": z_exp,
                                   "identity_from": "capture" if real else "reference",
                                   "z_id": z_id, "vertices": verts}})
    _, _, smile_jaw = _synthetic_faces()
    sweep = np.zeros(len(BLENDSHAPE_NAMES))
    sweep[BLENDSHAPE_INDEX["mouthLeft"]] = sweep[BLENDSHAPE_INDEX["mouthRight"]] = 1.0
    extreme = np.zeros(len(BLENDSHAPE_NAMES))
    extreme[BLENDSHAPE_INDEX["jawOpen"]] = 2.5  # the Fig. 4 sweep's end: outside the training range
    bw_cases = []
    for name, w in (("zeros", np.zeros(len(BLENDSHAPE_NAMES))), ("jaw_open_smile", smile_jaw),
                    ("mouth_left_plus_right", sweep), ("jaw_open_2.5", extreme)):
        z_exp = onnx.run("expression_encoder", weights=w)
        z_id = onnx.run("identity_encoder", neutral=onnx.reference)
        w0 = w.copy()
        w0[0] = 0.0
        linear = onnx.reference.astype(np.float64) + w0 @ onnx.linear.astype(np.float64)
        bw_cases.append({"name": name, "input": {"blendweights": w},
                         "expected": {"z_exp": z_exp, "z_id": z_id,
                                      "vertices": onnx.run("decoder", z_id=z_id, z_exp=z_exp),
                                      "linear_vertices": linear}})
    return _round({
        "format": "mimic.face-landmark-input-vectors", "version": 1, "generator": GENERATOR,
        "reference": "training/vae/vectors.py landmark_input (= landmarks.normalize_landmarks(points, y_down=True) "
                     "of the first 468 landmarks' x·w, y·h); model outputs: onnxruntime CPU on models/face",
        "model": {"vae_json_sha256": onnx.sha, "preset": onnx.meta["preset"], "n_id": onnx.meta["n_id"],
                  "n_exp": onnx.meta["n_exp"]},
        "tolerance": MODEL_TOLERANCE,
        "notes": "landmarks_normalized: 478 x [x, y, z] flattened (z unused); landmark_input: 468 x [x, y]; z_id: "
                 "identity_encoder of the frame's capture.canonical_space_vertices (identity_from 'capture') or of "
                 "vae.json's reference; vertices: decoder(z_id, z_exp), 468 x [x, y, z] cm; linear_vertices: "
                 "reference + sum_k b_k * linear.bin row k (row 0, _neutral, ignored)",
        "cases": cases,
        "blendweight_cases": bw_cases,
    })


def write(doc: dict, path: Path) -> None:
    path.write_text(json.dumps(doc, separators=(",", ":")) + "\n")


def main() -> int:
    write(capture_vectors(), CAPTURE_PATH)
    write(landmark_vectors(), LANDMARK_PATH)
    for p in (CAPTURE_PATH, LANDMARK_PATH):
        print(f"wrote {p.relative_to(ROOT)}  ({p.stat().st_size / 1024:.0f} KiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
