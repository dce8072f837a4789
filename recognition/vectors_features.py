"""Writes the shared feature vectors, tests/vectors/features.v1.json (Python is the reference).

    python -m recognition.vectors_features                     # regenerate (deterministic)
    python -m recognition.vectors_features --record-astronaut  # one-off: re-record the real face

The real face is read from tests/vectors/astronaut_landmarks.json, recorded once with MediaPipe
(landmarks, blendshapes and the OpenCV crop) from frame 0 of the fixture performance as it was then
(the astronaut, neutral, slightly tilted), so regeneration needs neither MediaPipe nor the fixture
and is bit-identical: every other case is derived from it with fixed transforms or a seeded
generator, and every stored float is rounded to 10 significant digits so last-ulp libm differences
cannot change the file. --record-astronaut re-records it from
.cache/fixtures/performers/astronaut/neutral.png (the same face without the tilt), which changes
every vector and test built on the recording.
Checked by tests/test_recognition_features.py and web/src/features/parity.test.ts.
"""

from __future__ import annotations

import argparse
import base64
import json
import math
from pathlib import Path

import numpy as np

from recognition.features import FeatureError, extract_features, normalize_face, schema_json
from recognition.features.landmarks import LEFT_EYE_CONTOUR, RIGHT_EYE_CONTOUR

ROOT = Path(__file__).resolve().parents[1]
VECTORS_PATH = ROOT / "tests" / "vectors" / "features.v1.json"
RECORDING_PATH = ROOT / "tests" / "vectors" / "astronaut_landmarks.json"
FIXTURE_PNG = ROOT / ".cache" / "fixtures" / "performers" / "astronaut" / "neutral.png"
MODEL_PATH = ROOT / "public" / "models" / "face_landmarker.task"
GENERATOR = "python -m recognition.vectors_features"
TOLERANCE = {"abs": 1e-6, "rel": 1e-6}
SEED = 20240601


def r10(x: float) -> float:
    """Round to 10 significant digits (see module docstring)."""
    return float(f"{x:.10g}")


def rlist(a) -> list:
    """Nested list of rounded floats; non-finite values become null (JSON has no NaN)."""
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0:
        v = float(arr)
        return r10(v) if math.isfinite(v) else None
    return [rlist(x) for x in arr]


def from_json_points(points) -> np.ndarray | None:
    """Landmarks as stored in the vectors (null coordinate = NaN) back to an array."""
    if points is None:
        return None
    return np.array([[np.nan if v is None else v for v in p] for p in points], dtype=np.float64)


def b64_crop(crop: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(crop, dtype=np.uint8).tobytes()).decode("ascii")


def crop_from_b64(text: str) -> np.ndarray:
    """A stored 100 x 100 uint8 crop (row-major, base64)."""
    return np.frombuffer(base64.b64decode(text), dtype=np.uint8).reshape(100, 100).copy()


def record_astronaut() -> None:
    """Run MediaPipe on the fixture frame once and store what the vectors are built from."""
    import cv2
    import mediapipe as mp
    from mediapipe.tasks.python import BaseOptions, vision

    from recognition.features import make_crop

    rgb = cv2.cvtColor(cv2.imread(str(FIXTURE_PNG)), cv2.COLOR_BGR2RGB)
    options = vision.FaceLandmarkerOptions(base_options=BaseOptions(model_asset_path=str(MODEL_PATH)),
                                           output_face_blendshapes=True, running_mode=vision.RunningMode.IMAGE,
                                           num_faces=1)
    landmarker = vision.FaceLandmarker.create_from_options(options)
    try:
        result = landmarker.detect(mp.Image(image_format=mp.ImageFormat.SRGB, data=np.ascontiguousarray(rgb)))
    finally:
        landmarker.close()
    pts = [[float(p.x), float(p.y), float(p.z)] for p in result.face_landmarks[0]]
    shapes = [float(c.score) for c in sorted(result.face_blendshapes[0], key=lambda c: c.index)]
    h, w = rgb.shape[:2]
    frame = normalize_face(np.array(pts), w, h)
    rec = {
        "format": "mimic.landmarks-recording", "version": 1,
        "source": ".cache/fixtures/performers/astronaut/neutral.png (the astronaut's neutral fixture frame)",
        "recorder": GENERATOR + " --record-astronaut",
        "image_width_px": w, "image_height_px": h,
        "landmarks_normalized": pts, "blendshapes": shapes,
        "crop_grey_b64": b64_crop(make_crop(rgb, frame.matrix_px_to_crop)),
    }
    RECORDING_PATH.write_text(json.dumps(rec, separators=(",", ":")) + "\n")
    print(f"wrote {RECORDING_PATH.relative_to(ROOT)}")


def similarity_copy(points_norm: np.ndarray, w: int, h: int, new_w: int, new_h: int,
                    angle_rad: float, scale: float, shift_px: tuple[float, float]) -> np.ndarray:
    """The same face rotated / scaled about its centre and shifted, in a new image size."""
    px = points_norm * [w, h, w]
    c = px[:, :2].mean(axis=0)
    cs, sn = math.cos(angle_rad), math.sin(angle_rad)
    xy = (px[:, :2] - c) @ np.array([[cs, sn], [-sn, cs]]) * scale + c + shift_px
    z = px[:, 2] * scale
    return np.column_stack([xy[:, 0] / new_w, xy[:, 1] / new_h, z / new_w])


def pattern_crop(rng: np.random.Generator) -> np.ndarray:
    """A deterministic test card: a vertical step edge on the left, a horizontal one at the bottom
    right, a diagonal ramp top right, plus seeded noise (so LBP sees ties and non-uniform codes)."""
    y, x = np.mgrid[0:100, 0:100]
    img = np.where(x < 30, 40.0, 200.0)
    img = np.where((x >= 50) & (y >= 60), np.where(y < 75, 90.0, 160.0), img)
    img = np.where((x >= 50) & (y < 50), 2.0 * (x + y) % 256, img)
    img += rng.integers(-6, 7, size=img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)


def face_case(name: str, note: str, points, w, h, blendshapes=None, crop=None) -> dict:
    pts_json = None if points is None else rlist(points)
    inp: dict = {"landmarks_normalized": pts_json, "image_width_px": w, "image_height_px": h}
    if blendshapes is not None:
        inp["blendshapes"] = rlist(blendshapes)
    if crop is not None:
        inp["crop_grey_b64"] = b64_crop(crop)
    expected = compute_expected(inp)
    return {"name": name, "note": note, "input": inp, "expected": expected}


def compute_expected(inp: dict) -> dict:
    """Everything the Python reference computes from one case's input (used by the test too)."""
    exp: dict = {}
    crop = crop_from_b64(inp["crop_grey_b64"]) if "crop_grey_b64" in inp else None
    if "landmarks_normalized" in inp:
        try:
            frame = normalize_face(from_json_points(inp["landmarks_normalized"]), inp["image_width_px"],
                                   inp["image_height_px"])
            blocks = extract_features(frame, inp.get("blendshapes"), crop)
        except FeatureError as e:
            return {"error": e.reason}
        exp["matrix_px_to_crop"] = rlist(frame.matrix_px_to_crop)
        exp["roll_rad"] = r10(frame.roll_rad)
        exp["interocular_px"] = r10(frame.interocular_px)
        exp["landmarks_crop_px"] = rlist(frame.landmarks_crop_px)
        exp.update({k: rlist(v) for k, v in blocks.items()})
    elif crop is not None:
        from recognition.features import hog_features, lbp_features

        exp["hog"] = rlist(hog_features(crop))
        exp["lbp"] = rlist(lbp_features(crop))
    return exp


def build() -> dict:
    rec = json.loads(RECORDING_PATH.read_text())
    w, h = rec["image_width_px"], rec["image_height_px"]
    pts = np.array(rec["landmarks_normalized"], dtype=np.float64)
    shapes = rec["blendshapes"]
    real_crop = crop_from_b64(rec["crop_grey_b64"])
    rng = np.random.default_rng(SEED)
    cases = [face_case("real_face", "astronaut fixture frame 0: MediaPipe landmarks, blendshapes, OpenCV crop",
                       pts, w, h, shapes, real_crop)]
    for i, (nw, nh, ang, sc, sh) in enumerate([(640, 480, 0.25, 1.0, (0.0, 0.0)), (640, 480, -0.15, 0.6, (-90.0, 40.0)),
                                               (1280, 720, 0.1, 1.7, (300.0, 120.0))]):
        cases.append(face_case(f"real_face_similarity_{i}",
                               f"real_face rotated {ang} rad, scaled {sc}, shifted {sh} px in {nw}x{nh}: "
                               "eq5 and mesh equal real_face's",
                               similarity_copy(pts, w, h, nw, nh, ang, sc, sh), nw, nh))
    closed = pts.copy()
    for contour in (RIGHT_EYE_CONTOUR, LEFT_EYE_CONTOUR):
        idx = list(contour)
        # Lids flattened onto the line through the eye corners: eyelid heights ~0.
        a, b = closed[idx[0], :2], closed[idx[8], :2]
        t = np.clip(((closed[idx, :2] - a) @ (b - a)) / np.dot(b - a, b - a), 0, 1)
        closed[idx, :2] = a + t[:, None] * (b - a)
    cases.append(face_case("closed_eyes", "real_face with both lid contours flattened onto the corner line", closed, w, h))
    noisy = pts + rng.normal(0.0, 0.0005, size=pts.shape)
    cases.append(face_case("real_face_noisy", "real_face with seeded landmark noise (sigma 0.0005)", noisy, w, h, shapes))
    cases.append(face_case("no_face", "landmarks null -> error no_face", None, w, h))
    same = np.tile(pts[:1], (len(pts), 1))
    cases.append(face_case("zero_interocular", "every landmark at one point -> degenerate_eyes", same, w, h))
    nan = pts.copy()
    nan[200, 1] = np.nan
    cases.append(face_case("non_finite", "one NaN coordinate (stored as null) -> non_finite", nan, w, h))
    cases.append(face_case("too_few_landmarks", "100 points -> too_few_landmarks", pts[:100], w, h))
    cases.append(face_case("bad_image_size", "image width 0 -> bad_image_size", pts, 0, h))
    cases.append(face_case("bad_blendshapes", "51 scores -> bad_blendshapes", pts, w, h, shapes[:51]))
    card = pattern_crop(rng)
    cases.append({"name": "pattern_crop", "note": "synthetic test card (edges, ramp, seeded noise), crop only",
                  "input": {"crop_grey_b64": b64_crop(card)}, "expected": compute_expected({"crop_grey_b64": b64_crop(card)})})
    flat = np.full((100, 100), 128, dtype=np.uint8)
    cases.append({"name": "flat_crop", "note": "uniform grey: HoG all zero (eps keeps it finite), LBP all label 'all ones'",
                  "input": {"crop_grey_b64": b64_crop(flat)}, "expected": compute_expected({"crop_grey_b64": b64_crop(flat)})})
    return {"format": "mimic.features-vectors", "version": 1, "generator": GENERATOR, "seed": SEED,
            "tolerance": TOLERANCE, "schema": schema_json(), "cases": cases}


def dumps(doc: dict) -> str:
    """One case per line, so a diff points at the case that changed."""
    head = {k: v for k, v in doc.items() if k != "cases"}
    body = ",\n".join(json.dumps(c, separators=(",", ":")) for c in doc["cases"])
    return json.dumps(head, separators=(",", ":"))[:-1] + ',"cases":[\n' + body + "\n]}\n"


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record-astronaut", action="store_true", help="re-record the real face with MediaPipe first")
    args = ap.parse_args(argv)
    if args.record_astronaut:
        record_astronaut()
    VECTORS_PATH.write_text(dumps(build()))
    print(f"wrote {VECTORS_PATH.relative_to(ROOT)} ({VECTORS_PATH.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
