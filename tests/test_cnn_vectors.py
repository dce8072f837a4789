"""tests/vectors/cnn_tiny.v1.json (the tiny CNN's browser vectors, with the ONNX model embedded) is
self-consistent: format fields, the embedded model's hash, names and shapes, and onnxruntime on the
embedded model reproduces the expected outputs. Regenerate with
`.venv/bin/python -m training.cnn.smoke --vectors tests/vectors/cnn_tiny.v1.json`."""

import base64
import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

VECTORS = Path(__file__).resolve().parent / "vectors" / "cnn_tiny.v1.json"
LABELS = ["anger", "disgust", "fear", "joy", "neutral", "sadness", "surprise"]


@pytest.fixture(scope="module")
def doc():
    return json.loads(VECTORS.read_text())


@pytest.fixture(scope="module")
def model_bytes(doc):
    return base64.b64decode(doc["model_onnx_b64"], validate=True)


def test_format_and_version_fields(doc, model_bytes):
    assert doc["format"] == "mimic.cnn-vectors" and doc["version"] == 1
    assert doc["kind"] == "cnn" and doc["preset"] == "tiny"
    assert doc["labels"] == LABELS
    assert len(model_bytes) == doc["model_bytes"]
    assert hashlib.sha256(model_bytes).hexdigest() == doc["model_sha256"]
    assert list(doc["inputs"]) == ["image"] and list(doc["outputs"]) == ["logits", "probabilities"]
    assert doc["inputs"]["image"] == {"shape": [1, 1, 100, 100], "dims": ["batch", 1, 100, 100], "dtype": "float32",
                                      "from": "pixels_u8 / 255, row-major"}
    for name, spec in doc["outputs"].items():
        assert spec == {"shape": [1, 7], "dims": ["batch", 7], "dtype": "float32", "expected": f"expected_{name}"}
    assert 0 < doc["tolerance"]["abs"] <= 1e-3
    assert doc["measured_ort_cpu_max_abs_diff"] < 1e-4
    prov = doc["provenance"]
    assert prov["command"].startswith("python -m training.cnn.")
    assert {"python", "torch", "onnx", "onnxruntime", "numpy"} <= set(prov["versions"])
    assert prov["config"]["preset"] == "tiny" and prov["config"]["seed"] == 0 and prov["opset"] == 17
    assert VECTORS.stat().st_size < 400_000
    assert 1 <= len(doc["cases"]) <= 16
    for case in doc["cases"]:
        assert len(case["pixels_u8"]) == 100 * 100 and all(0 <= v <= 255 and int(v) == v for v in case["pixels_u8"])
        assert len(case["expected_logits"]) == len(case["expected_probabilities"]) == 7
        assert case["expected_label"] == LABELS[int(np.argmax(case["expected_logits"]))]
        assert sum(case["expected_probabilities"]) == pytest.approx(1.0, abs=1e-5)
        # The probabilities are the softmax of the logits.
        z = np.exp(np.asarray(case["expected_logits"], np.float64) - max(case["expected_logits"]))
        assert np.abs(z / z.sum() - case["expected_probabilities"]).max() < 1e-5


def test_embedded_model_reproduces_expected_outputs(doc, model_bytes):
    onnx = pytest.importorskip("onnx")
    ort = pytest.importorskip("onnxruntime")
    proto = onnx.load_from_string(model_bytes)
    onnx.checker.check_model(proto, full_check=True)
    meta = json.loads({p.key: p.value for p in proto.metadata_props}["mimic.cnn"])
    assert meta["labels"] == LABELS and meta["kind"] == "cnn" and meta["config"] == doc["provenance"]["config"]

    sess = ort.InferenceSession(model_bytes, providers=["CPUExecutionProvider"])
    for got, specs in ((sess.get_inputs(), doc["inputs"]), (sess.get_outputs(), doc["outputs"])):
        assert [v.name for v in got] == list(specs)
        for v in got:
            assert v.type == "tensor(float)" and list(v.shape) == specs[v.name]["dims"]

    tol = doc["tolerance"]["abs"]
    images = np.stack([np.asarray(c["pixels_u8"], np.float32).reshape(1, 100, 100) / 255.0 for c in doc["cases"]])
    single = [sess.run(None, {"image": images[i:i + 1]}) for i in range(len(images))]
    batch = sess.run(None, {"image": images})
    for i, case in enumerate(doc["cases"]):
        for j, name in enumerate(doc["outputs"]):
            want = np.asarray(case[doc["outputs"][name]["expected"]])
            assert single[i][j].shape == tuple(doc["outputs"][name]["shape"])
            # CPU onnxruntime is what the file measured (< 1e-4); the JS tolerance is looser.
            assert np.abs(single[i][j][0] - want).max() < 1e-4
            assert np.abs(batch[j][i] - want).max() <= tol
        assert LABELS[int(np.argmax(single[i][1][0]))] == case["expected_label"]

