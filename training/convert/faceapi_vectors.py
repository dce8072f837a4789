"""One-off: reference outputs of face-api's FaceExpressionNet, computed by tfjs itself.

    python -m training.convert.faceapi_vectors [--out tests/vectors/canonical_faceapi.v1.json]

Builds a handful of 112 x 112 RGB inputs, runs them through face-api's own network and loader
(node training/convert/faceapi_reference.cjs: @vladmandic/face-api's Node build on
@tensorflow/tfjs, plain JS cpu backend) and stores inputs, expected probabilities, tolerance and
provenance in a versioned vector file. The converter and tests/test_convert_faceapi.py (and
web/src/canonical/faceapiOnnx.test.ts) check the ONNX model against it.

Inputs: three deterministic synthetic images (flat grey, an RGB gradient, seeded noise) and
crops of the astronaut fixture frame (frame 0 of the fixture performance as it was then,
re-rendered here without writing the video; needs MediaPipe like the fixture itself), cut with
the MediaPipe landmarks recorded in tests/vectors/astronaut_landmarks.json. Regenerate only when
the face-api version changes, and bump the file version when the inputs change.
"""

from __future__ import annotations

import argparse
import base64
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from .crop import FACEAPI_BOX_SCALE, FACEAPI_SIZE, box_crop_square, landmark_box
from .faceapi import LABELS, ROOT, VECTORS_PATH, package_info

REFERENCE_SCRIPT = ROOT / "training" / "convert" / "faceapi_reference.cjs"
LANDMARKS_PATH = ROOT / "tests" / "vectors" / "astronaut_landmarks.json"
TOLERANCE_ABS = 1e-4  # on each probability; tfjs cpu vs float32 PyTorch/onnxruntime differ by ~1e-7
SIGNIFICANT_DIGITS = 9


def synthetic_inputs() -> list[tuple[str, str, np.ndarray]]:
    s = FACEAPI_SIZE
    grey = np.full((s, s, 3), 128, np.uint8)
    yy, xx = np.mgrid[0:s, 0:s].astype(np.float64)
    gradient = np.stack([xx / (s - 1) * 255, yy / (s - 1) * 255, (1 - xx / (s - 1)) * 200 + 30], axis=-1)
    noise = np.random.default_rng(20240611).integers(0, 256, (s, s, 3), dtype=np.uint8)
    return [
        ("grey", "flat mid grey (128, 128, 128)", grey),
        ("gradient", "R = x ramp, G = y ramp, B = reversed x ramp 30..230", np.round(gradient).astype(np.uint8)),
        ("noise", "uniform RGB noise, numpy default_rng(20240611).integers(0, 256)", noise),
    ]


# The head pose of frame 0 of the fixture performance these vectors were made from (seed 7, the
# single 61 s clip that the per-performer takes replaced), so the frame still renders bit for bit.
ASTRONAUT_FRAME_POSE = dict(tx=0.09384312837455912, ty=-2.6284864950918343, roll_deg=2.475517650919354,
                            scale=1.019877845867359)


def astronaut_frame() -> np.ndarray:
    """Frame 0 of the fixture performance (640x480, neutral face), rendered exactly as the generator did."""
    from training.fixtures.performers import load_performer
    from training.fixtures.rig import FaceRig, HeadPose

    rec = json.loads(LANDMARKS_PATH.read_text())
    size = (rec["image_width_px"], rec["image_height_px"])
    rig = FaceRig(*load_performer("astronaut"), size)
    return rig.render({}, HeadPose(**ASTRONAUT_FRAME_POSE))


def astronaut_inputs() -> list[tuple[str, str, np.ndarray]]:
    rec = json.loads(LANDMARKS_PATH.read_text())
    w, h = rec["image_width_px"], rec["image_height_px"]
    lm = np.asarray(rec["landmarks_normalized"], dtype=np.float64)[:, :2] * [w, h]
    frame = astronaut_frame()
    tight = box_crop_square(frame, landmark_box(lm))
    wide = box_crop_square(frame, landmark_box(lm, FACEAPI_BOX_SCALE))
    src = "astronaut fixture frame 0, box from tests/vectors/astronaut_landmarks.json (all 478 points)"
    return [
        ("astronaut_tight", f"{src}: tight landmark box, zero-padded to a centred square, INTER_AREA to 112", tight),
        ("astronaut_1.07", f"{src}: landmark box scaled 1.07x about its centre (about face-api's detector box)", wide),
        ("astronaut_tight_mirrored", f"{src}: the tight crop mirrored left-right", np.ascontiguousarray(tight[:, ::-1])),
    ]


def run_reference(cases: list[tuple[str, str, np.ndarray]]) -> dict:
    payload = {"inputs": [{"name": n, "rgb_b64": base64.b64encode(a.tobytes()).decode()} for n, _, a in cases]}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "inputs.json"
        path.write_text(json.dumps(payload))
        proc = subprocess.run(["node", str(REFERENCE_SCRIPT), str(path)], cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"faceapi_reference.cjs failed:\n{proc.stderr}")
    # tfjs prints a banner about tfjs-node; the result is the one JSON line.
    line = next(ln for ln in proc.stdout.splitlines() if ln.startswith("{"))
    return json.loads(line)


def build(out: Path) -> dict:
    info = package_info()
    cases = synthetic_inputs() + astronaut_inputs()
    for name, _, a in cases:
        assert a.shape == (FACEAPI_SIZE, FACEAPI_SIZE, 3) and a.dtype == np.uint8, name
    ref = run_reference(cases)
    if ref["package"] != f"{info['package']}@{info['version']}":
        raise RuntimeError(f"reference ran {ref['package']}, node_modules has {info['version']}")
    by_name = {o["name"]: o["probabilities"] for o in ref["outputs"]}
    doc = {
        "format": "mimic.canonical-vectors",
        "version": 1,
        "model": "face-api FaceExpressionNet (models/canonical/face_expression.onnx)",
        "provenance": {
            "reference": f"{ref['package']} FaceExpressionNet.forward, @tensorflow/tfjs {ref['tfjs']} "
                         f"({ref['backend']} backend) in Node {node_version()}",
            "script": "python -m training.convert.faceapi_vectors (node training/convert/faceapi_reference.cjs)",
            "weights_sha256": info["files"],
        },
        "labels": list(LABELS),
        "input": {"height": FACEAPI_SIZE, "width": FACEAPI_SIZE, "channels": 3, "dtype": "uint8",
                  "layout": "row-major HWC, RGB; rgb_b64 is base64 of the 37632 bytes"},
        "tolerance": {"abs": TOLERANCE_ABS, "note": "max |p_onnx - p_tfjs| over the 7 probabilities"},
        "cases": [],
    }
    for name, desc, a in cases:
        p = [float(f"{v:.{SIGNIFICANT_DIGITS}g}") for v in by_name[name]]
        doc["cases"].append({"name": name, "description": desc,
                             "rgb_b64": base64.b64encode(a.tobytes()).decode(),
                             "expected": p, "expected_label": LABELS[int(np.argmax(p))]})
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(out.suffix + ".part")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    tmp.replace(out)
    return doc


def node_version() -> str:
    return subprocess.run(["node", "--version"], capture_output=True, text=True, check=True).stdout.strip()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=VECTORS_PATH)
    args = ap.parse_args(argv)
    doc = build(args.out)
    for c in doc["cases"]:
        top = sorted(zip(c["expected"], LABELS), reverse=True)[:2]
        print(f"  {c['name']:26s} {top[0][1]} {top[0][0]:.3f}, then {top[1][1]} {top[1][0]:.3f}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
