"""The Python reference of the `cnn` feature block, and its shared vectors.

    python -m training.convert.faceapi_features [--out tests/vectors/canonical_faceapi_features.v1.json]

The block is face-api FaceExpressionNet's embedding: onnxruntime (CPU) on the committed
models/canonical/face_expression.onnx, output `features` (256 values, the pooled last-conv
activations its FC layer reads), fed the same crop the browser cuts (training.convert.crop:
the landmark box zero-padded to a square, 112 x 112 RGB). The vectors take their inputs from
tests/vectors/canonical_faceapi.v1.json (by case name, so the crops are stored once) and store the
expected embedding per case; web/src/canonical/faceapiOnnx.test.ts runs onnxruntime-web on the
same crops and compares. Regenerate whenever the model file changes (its sha256 is in the file).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from . import faceapi as fa
from .crop import FACEAPI_SIZE, box_crop_square, landmark_box

OUT_PATH = fa.ROOT / "tests" / "vectors" / "canonical_faceapi_features.v1.json"
MODEL_PATH = fa.DEFAULT_OUT
# float32 onnxruntime CPU vs the wasm backend: sums of 256 x 49 products; 1e-7 apart in practice.
TOLERANCE = {"abs": 1e-4, "rel": 1e-4}
SIGNIFICANT_DIGITS = 8


def cnn_features(crops_rgb: np.ndarray, model_path: Path = MODEL_PATH) -> np.ndarray:
    """(N, 112, 112, 3) uint8 RGB crops -> (N, 256) float64, the `cnn` block of each."""
    x = np.asarray(crops_rgb)
    if x.ndim != 4 or x.shape[1:] != (FACEAPI_SIZE, FACEAPI_SIZE, 3):
        raise ValueError(f"crops must be (N, {FACEAPI_SIZE}, {FACEAPI_SIZE}, 3) RGB, got {x.shape}")
    return fa.run_onnx(model_path, x.astype(np.float32), fa.FEATURES_NAME).astype(np.float64)


def cnn_block(rgb: np.ndarray, landmarks_px: np.ndarray, box_scale: float = 1.0, model_path: Path = MODEL_PATH) -> np.ndarray:
    """The `cnn` block of one face: crop from the landmark box as the browser does, then the network."""
    return cnn_features(box_crop_square(rgb, landmark_box(landmarks_px, box_scale))[None], model_path)[0]


def build(out: Path = OUT_PATH) -> dict:
    src = fa.load_vectors()
    crops = np.stack([fa.decode_input(c["rgb_b64"]) for c in src["cases"]])
    feats = cnn_features(crops)
    side = json.loads(MODEL_PATH.with_name(MODEL_PATH.name + ".json").read_text())
    doc = {
        "format": "mimic.cnn-feature-vectors",
        "version": 1,
        "generator": "python -m training.convert.faceapi_features",
        "model": {"file": "models/canonical/face_expression.onnx", "sha256": side["sha256"], "output": fa.FEATURES_NAME},
        "inputs": "tests/vectors/canonical_faceapi.v1.json (rgb_b64 of the case with the same name)",
        "tolerance": TOLERANCE,
        "cases": [{"name": c["name"], "expected": [float(f"{v:.{SIGNIFICANT_DIGITS}g}") for v in f]}
                  for c, f in zip(src["cases"], feats)],
    }
    tmp = out.with_suffix(out.suffix + ".part")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    tmp.replace(out)
    return doc


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT_PATH)
    args = ap.parse_args(argv)
    doc = build(args.out)
    print(f"wrote {args.out}: {len(doc['cases'])} cases of {len(doc['cases'][0]['expected'])} values")
    return 0


if __name__ == "__main__":
    sys.exit(main())
