"""face-api FaceExpressionNet -> ONNX (training.convert.faceapi) against face-api's own tfjs outputs.

The vectors (tests/vectors/canonical_faceapi.v1.json) were produced once by face-api's network
on @tensorflow/tfjs (python -m training.convert.faceapi_vectors). Conversion tests need the npm
devDependency @vladmandic/face-api (node_modules) and PyTorch/onnx; the committed-model tests
need only onnxruntime.
"""

from __future__ import annotations

import base64
import hashlib
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from training.convert import faceapi as fa

ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "canonical" / "face_expression.onnx"
SIDECAR = MODEL.with_name(MODEL.name + ".json")
VECTORS = json.loads(fa.VECTORS_PATH.read_text())

needs_faceapi = pytest.mark.skipif(
    not (fa.PACKAGE_DIR / fa.MANIFEST).exists(),
    reason="node_modules/@vladmandic/face-api is missing (npm install; it is a devDependency that supplies the weights)")


def _needs(*modules: str):
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    return pytest.mark.skipif(bool(missing), reason=f"{', '.join(missing)} not installed (requirements/train.txt)")


def vector_inputs() -> np.ndarray:
    return np.stack([fa.decode_input(c["rgb_b64"]) for c in VECTORS["cases"]]).astype(np.float32)


def expected() -> np.ndarray:
    return np.array([c["expected"] for c in VECTORS["cases"]])


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """A fresh conversion into a temporary folder (no model card)."""
    out = tmp_path_factory.mktemp("faceapi") / "face_expression.onnx"
    side = fa.convert(out, fa.VECTORS_PATH, card=False, log=lambda *_: None)
    return out, side


def test_vectors_are_well_formed():
    assert VECTORS["format"] == "mimic.canonical-vectors" and VECTORS["version"] == 1
    assert VECTORS["labels"] == list(fa.LABELS)
    assert len(VECTORS["cases"]) >= 6
    for c in VECTORS["cases"]:
        assert len(base64.b64decode(c["rgb_b64"])) == 112 * 112 * 3, c["name"]
        assert len(c["expected"]) == 7 and abs(sum(c["expected"]) - 1) < 1e-5, c["name"]
        assert c["expected_label"] == fa.LABELS[int(np.argmax(c["expected"]))]
    # The real face smiles (the fixture's rest pose does): face-api says happy on every crop of it.
    assert {c["expected_label"] for c in VECTORS["cases"] if c["name"].startswith("astronaut")} == {"happy"}


def test_sidecar_checksum_and_interface():
    side = json.loads(SIDECAR.read_text())
    assert side["sha256"] == hashlib.sha256(MODEL.read_bytes()).hexdigest()
    assert side["bytes"] == MODEL.stat().st_size
    assert side["labels"] == list(fa.LABELS)
    assert side["input"]["name"] == "input" and side["input"]["shape"] == ["batch", 112, 112, 3]
    assert side["output"]["name"] == "probabilities"
    assert side["provenance"]["package"] == "@vladmandic/face-api" and side["licence"].startswith("MIT")
    assert side["preprocessing"]["mean_rgb"] == list(fa.MEAN_RGB)
    assert (MODEL.parent / side["model_card"]).exists()


@_needs("onnxruntime")
def test_committed_onnx_matches_tfjs_vectors():
    p = fa.run_onnx(MODEL, vector_inputs())
    diff = np.abs(p - expected()).max()
    assert diff <= VECTORS["tolerance"]["abs"], f"max |dp| {diff:.3g}"
    assert (p.argmax(1) == expected().argmax(1)).all()
    # Batch size is dynamic, and one-at-a-time gives the same answer.
    one = fa.run_onnx(MODEL, vector_inputs()[3:4])
    np.testing.assert_allclose(one[0], p[3], atol=1e-6)


@needs_faceapi
def test_installed_package_is_the_one_converted():
    side = json.loads(SIDECAR.read_text())
    info = fa.package_info()
    assert info["version"] == side["provenance"]["version"]
    assert info["files"] == side["provenance"]["members"]
    assert info["files"] == VECTORS["provenance"]["weights_sha256"]


@needs_faceapi
def test_dequantised_weights_cover_the_graph():
    w = fa.load_weights()
    manifest = json.loads((fa.PACKAGE_DIR / fa.MANIFEST).read_text())
    specs = {s["name"]: s for g in manifest for s in g["weights"]}
    assert set(w) == set(specs)
    for name, s in specs.items():
        assert list(w[name].shape) == s["shape"] and w[name].dtype == np.float32
        if q := s.get("quantization"):
            assert w[name].min() >= q["min"] - 1e-6 and w[name].max() <= q["min"] + 255 * q["scale"] + 1e-6
    assert w["dense0/conv0/filters"].shape == (3, 3, 3, 32) and w["fc/weights"].shape == (256, 7)


@needs_faceapi
@_needs("torch", "onnx", "onnxruntime")
def test_fresh_conversion_matches_tfjs_vectors(fresh):
    out, side = fresh
    check = side["verification"]
    tol = VECTORS["tolerance"]["abs"]
    assert check["onnxruntime_vs_tfjs_max_abs"] <= tol and check["torch_vs_tfjs_max_abs"] <= tol
    assert check["onnxruntime_vs_torch_max_abs"] <= 1e-5
    assert check["features_onnxruntime_vs_torch_max_abs"] <= 1e-4
    assert check["labels_agree"]
    assert side["sha256"] == hashlib.sha256(out.read_bytes()).hexdigest()


@needs_faceapi
@_needs("torch", "onnx", "onnxruntime")
def test_committed_onnx_matches_fresh_conversion(fresh):
    out, _ = fresh
    x = np.concatenate([vector_inputs(),
                        np.random.default_rng(1).integers(0, 256, (3, 112, 112, 3)).astype(np.float32)])
    np.testing.assert_allclose(fa.run_onnx(MODEL, x), fa.run_onnx(out, x), atol=1e-6)
    np.testing.assert_allclose(fa.run_onnx(MODEL, x, fa.FEATURES_NAME), fa.run_onnx(out, x, fa.FEATURES_NAME), atol=1e-5)


@needs_faceapi
@_needs("torch")
def test_symmetric_padding_would_not_match():
    """Negative control: the vectors tell TensorFlow's SAME padding from PyTorch-style symmetric padding."""
    model = fa.build_torch_model(fa.load_weights())
    for m in model.modules():
        if type(m).__name__ == "Conv" and m.stride == 2:
            m.pad = (1, 1, 1, 1)
    p, _ = fa.run_torch(model, vector_inputs())
    assert np.abs(p - expected()).max() > 0.1


# --- the `cnn` feature block: the second output `features` ----------------------------------------

FEATURE_VECTORS = json.loads((ROOT / "tests" / "vectors" / "canonical_faceapi_features.v1.json").read_text())


def test_feature_vectors_describe_the_committed_model():
    side = json.loads(SIDECAR.read_text())
    assert FEATURE_VECTORS["model"]["sha256"] == side["sha256"], "regenerate: python -m training.convert.faceapi_features"
    assert [c["name"] for c in FEATURE_VECTORS["cases"]] == [c["name"] for c in VECTORS["cases"]]
    assert [o["name"] for o in side["outputs"]] == ["probabilities", "features"]
    assert all(len(c["expected"]) == 256 for c in FEATURE_VECTORS["cases"])


@_needs("onnxruntime")
def test_committed_onnx_features_match_their_vectors():
    from training.convert.faceapi_features import cnn_features

    got = cnn_features(vector_inputs().astype(np.uint8))
    want = np.array([c["expected"] for c in FEATURE_VECTORS["cases"]])
    tol = FEATURE_VECTORS["tolerance"]
    np.testing.assert_allclose(got, want, atol=tol["abs"], rtol=tol["rel"])
    # The smiling astronaut and flat grey are far apart in the embedding; the mirrored crop stays close.
    names = [c["name"] for c in FEATURE_VECTORS["cases"]]
    a, m, g = (got[names.index(n)] for n in ("astronaut_tight", "astronaut_tight_mirrored", "grey"))
    assert np.linalg.norm(a - m) < 0.5 * np.linalg.norm(a - g)


@needs_faceapi
@_needs("onnxruntime")
def test_features_are_what_the_fc_layer_reads():
    """softmax(features @ W + b) with face-api's own FC weights gives the model's probabilities."""
    w = fa.load_weights()
    x = vector_inputs()
    f = fa.run_onnx(MODEL, x, fa.FEATURES_NAME).astype(np.float64)
    z = f @ w["fc/weights"] + w["fc/bias"]
    p = np.exp(z - z.max(1, keepdims=True))
    p /= p.sum(1, keepdims=True)
    np.testing.assert_allclose(p, fa.run_onnx(MODEL, x), atol=1e-5)


def test_cnn_block_size_is_the_schema_size():
    from recognition.features.schema import block_size

    assert block_size("cnn") == fa.FEATURES_SIZE == 256
