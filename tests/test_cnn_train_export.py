"""training.cnn: tiny training on the generated set, checkpoints, the r-CNN phases, ONNX export."""

import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("cv2")

from training.cnn import train as train_mod
from training.cnn.checkpoint import load_checkpoint
from training.cnn.config import CNNConfig, preset
from training.cnn.synthetic import make_synthetic


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cnn_tiny")
    assert train_mod.main(["--config", "tiny", "--data", "synthetic:30", "--out", str(out), "--epochs", "8",
                           "--set", "lr_step_epochs=6"]) == 0
    return out, None


def test_synthetic_set_is_deterministic_and_balanced():
    a, b = make_synthetic(3, seed=1), make_synthetic(3, seed=1)
    assert a.images.shape == (21, 100, 100) and a.images.dtype == np.uint8
    assert np.array_equal(a.images, b.images) and np.array_equal(a.labels, b.labels)
    assert np.all(np.bincount(a.labels, minlength=7) == 3)
    assert not np.array_equal(a.images, make_synthetic(3, seed=2).images)


def test_tiny_training_lowers_loss(tiny_run):
    out, _ = tiny_run
    hist = json.loads((out / "history.json").read_text())
    assert len(hist) == 8
    assert hist[-1]["train_loss"] < hist[0]["train_loss"] - 0.1
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sizes"] == {"train": 168, "val": 21, "test": 21}
    assert hist[5]["lr"] == pytest.approx(0.02) and hist[6]["lr"] == pytest.approx(0.002)  # seed 002's step schedule: /10 after lr_step_epochs


def test_checkpoint_round_trip_with_config(tiny_run):
    out, _ = tiny_run
    model, cfg, ckpt = load_checkpoint(out / "best.pt")
    assert cfg == CNNConfig.from_dict({**preset("tiny").to_dict(), "epochs": 8, "lr_step_epochs": 6})
    assert ckpt["kind"] == "cnn" and ckpt["labels"][3] == "joy" and ckpt["epoch"] >= 1
    assert json.loads((out / "config.json").read_text()) == cfg.to_dict()
    x = torch.rand(2, 1, 100, 100)
    again, _, _ = load_checkpoint(out / "best.pt")
    with torch.no_grad():
        assert torch.equal(model(x), again(x))
    with pytest.raises(ValueError, match="not a mimic.cnn-checkpoint"):
        torch.save({"x": 1}, out / "foreign.pt")
        load_checkpoint(out / "foreign.pt")


def test_training_is_deterministic(tmp_path):
    ds = make_synthetic(4, seed=0)
    cfg = preset("tiny", epochs=2)
    weights = []
    for run in ("a", "b"):
        train_mod.train(cfg, ds, tmp_path / run, log=lambda s: None)
        weights.append(torch.load(tmp_path / run / "last.pt", weights_only=False)["state_dict"])
    assert all(torch.equal(weights[0][k], weights[1][k]) for k in weights[0])


def test_rcnn_phase1_trains_w_h_from_zero_then_freezes(tiny_run, tmp_path):
    out, _ = tiny_run
    cfg = preset("tiny", rcnn_phase1_epochs=2, rcnn_phase2_epochs=2, rcnn_patience=5, pca_dim=8, pca_fit_max=100)
    trainer = train_mod.Trainer(cfg, make_synthetic(6, seed=0), tmp_path, kind="rcnn", init=out / "best.pt",
                                log=lambda s: None)
    summary = trainer.run()
    assert summary["w_h_abs_mean_after_phase1"] > 0  # phase 1 moved W_h away from its zero start
    last, _, ckpt = load_checkpoint(tmp_path / "last.pt")
    assert ckpt["kind"] == "rcnn" and bool(last.handcrafted_frozen)
    assert not last.fc1_handcrafted.weight.requires_grad
    assert torch.equal(last.fc1_handcrafted.weight, trainer.w_h_phase1)  # unchanged by phase 2
    # The CNN path was initialised from the CNN checkpoint, then trained on.
    assert [r["phase"] for r in trainer.history] == ["phase1", "phase1", "phase2", "phase2"]


def test_export_checker_onnxruntime_and_vectors(tiny_run, tmp_path):
    pytest.importorskip("onnx")
    ort = pytest.importorskip("onnxruntime")
    from training.cnn import export as export_mod

    out, _ = tiny_run
    vec = tmp_path / "cnn_tiny.v1.json"
    assert export_mod.main([str(out / "best.pt"), "--out", str(tmp_path / "m.onnx"), "--vectors", str(vec)]) == 0
    doc = json.loads(vec.read_text())
    assert doc["format"] == "mimic.cnn-vectors" and doc["labels"][0] == "anger" and len(doc["cases"]) == 4
    assert doc["measured_ort_cpu_max_abs_diff"] < 1e-4
    sess = ort.InferenceSession(str(tmp_path / "m.onnx"), providers=["CPUExecutionProvider"])
    assert [i.name for i in sess.get_inputs()] == ["image"]
    for case in doc["cases"]:
        img = np.asarray(case["pixels_u8"], np.float32).reshape(1, 1, 100, 100) / 255.0
        logits, probs = sess.run(None, {"image": img})
        assert np.abs(logits[0] - case["expected_logits"]).max() < doc["tolerance"]["abs"]
        assert np.abs(probs[0] - case["expected_probabilities"]).max() < doc["tolerance"]["abs"]
        assert probs[0].sum() == pytest.approx(1.0, abs=1e-5)
    meta = {p.key: p.value for p in __import__("onnx").load(str(tmp_path / "m.onnx")).metadata_props}
    assert json.loads(meta["mimic.cnn"])["labels"][3] == "joy"
    res = export_mod.export(out / "best.pt", tmp_path / "b.onnx", log=lambda s: None)
    assert res["max_abs_diff"] < 1e-4


def test_export_install_puts_the_network_where_the_app_lists_it(tiny_run, tmp_path):
    pytest.importorskip("onnx")
    pytest.importorskip("onnxruntime")
    from server.canonical_models import list_models, model_file
    from training.cnn import export as export_mod

    out, _ = tiny_run
    data = tmp_path / "data"
    args = [str(out / "best.pt"), "--out", str(tmp_path / "my run.onnx"), "--install", str(data), "--name", "My tiny CNN"]
    assert export_mod.main(args) == 0
    models, problems = list_models(data)
    assert problems == []
    (m,) = models
    assert m.id == "my-run" and m.name == "My tiny CNN" and m.labels[3] == "joy"
    assert m.input.shape == ["batch", 1, 100, 100] and m.input.layout == "NCHW" and m.input.crop == "aligned"
    assert model_file(data, "my-run").read_bytes() == (tmp_path / "my run.onnx").read_bytes()
