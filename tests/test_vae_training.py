"""Tiny end-to-end run of the face model: training lowers the loss, checkpoints round-trip, the
evaluate and export commands run, and landmark normalisation does what it says."""

from __future__ import annotations

import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.vae.topology import TopologyMissing, load_topology  # noqa: E402


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    try:
        load_topology()
    except TopologyMissing as exc:
        pytest.skip(str(exc))
    from training.vae.train import main

    out = tmp_path_factory.mktemp("vae-tiny")
    assert main(["--preset", "tiny", "--out", str(out)]) == 0
    return out


def test_training_lowers_the_loss(tiny_run):
    log = json.loads((tiny_run / "train_log.json").read_text())
    face = log["history"]["face"]
    assert face[-1]["l1_mm"] < 0.6 * face[0]["l1_mm"]
    assert log["config"]["preset"] == "tiny"
    assert log["history"]["landmarks"], "the landmark model was trained"


def test_checkpoint_carries_its_config_and_round_trips(tiny_run):
    from training.vae.config import preset
    from training.vae.synthetic import generate
    from training.vae.train import load_checkpoint

    cfg, face, lm, ckpt = load_checkpoint(tiny_run / "model.pt")
    assert cfg == preset("tiny")
    assert ckpt["data"]["kind"] == "synthetic" and ckpt["reference"].shape == (468, 3)
    data = generate(2, 3, seed=99)
    nt = torch.as_tensor(data.neutrals[data.identity], dtype=torch.float32)
    wt = torch.as_tensor(data.weights, dtype=torch.float32)
    a = face.predict_meshes(nt, wt)
    cfg2, face2, _, _ = load_checkpoint(tiny_run / "model.pt")
    torch.testing.assert_close(face2.predict_meshes(nt, wt), a, rtol=0, atol=0)
    assert lm is not None


def test_training_is_deterministic(tiny_run, tmp_path):
    from training.vae.train import main

    assert main(["--preset", "tiny", "--out", str(tmp_path), "--no-landmarks", "--epochs", "3"]) == 0
    assert main(["--preset", "tiny", "--out", str(tmp_path / "b"), "--no-landmarks", "--epochs", "3"]) == 0
    a = json.loads((tmp_path / "train_log.json").read_text())["history"]["face"]
    b = json.loads((tmp_path / "b" / "train_log.json").read_text())["history"]["face"]
    assert [r["l1_mm"] for r in a] == [r["l1_mm"] for r in b]


def test_evaluate_command_runs_on_the_tiny_model(tiny_run, capsys):
    from training.vae.evaluate import main

    assert main([str(tiny_run / "model.pt"), "--json", str(tiny_run / "eval.json")]) == 0
    printed = capsys.readouterr().out
    assert "VAE (neutral + blendweights)" in printed and "linear blendshape model" in printed
    res = json.loads((tiny_run / "eval.json").read_text())
    assert res["test_identities"] == 3 and res["test_meshes"] == 3 * 12
    for key in ("vae_mm", "linear_mm", "landmark_mm", "vae_neutral_mm"):
        assert np.isfinite(res[key]) and res[key] >= 0


def test_onnx_export_matches_pytorch(tiny_run):
    pytest.importorskip("onnx")
    pytest.importorskip("onnxruntime")
    from training.vae.export import main

    assert main([str(tiny_run / "model.pt"), "--out", str(tiny_run / "onnx")]) == 0
    meta = json.loads((tiny_run / "onnx" / "vae.json").read_text())
    assert set(meta["models"]) == {"identity_encoder", "expression_encoder", "decoder", "landmark_model"}
    assert all(m["max_abs_diff_vs_torch"] < 1e-4 for m in meta["models"].values())
    assert len(meta["reference"]) == 3 * 468 and len(meta["triangles"]) == 3 * 898


def test_landmark_normalisation():
    from training.vae.landmarks import normalize_landmarks
    from training.vae.topology import NOSE_BRIDGE, NOSE_TIP

    rng = np.random.default_rng(0)
    pts = rng.normal(size=(4, 468, 2))
    n = normalize_landmarks(pts)
    np.testing.assert_allclose(n[:, NOSE_TIP], 0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(n[:, NOSE_BRIDGE], axis=-1), 1, atol=1e-9)
    # invariant to translation and scale; torch gives the same numbers
    np.testing.assert_allclose(normalize_landmarks(pts * 3.5 + [10, -4]), n, atol=1e-9)
    np.testing.assert_allclose(normalize_landmarks(torch.as_tensor(pts)).numpy(), n, atol=1e-12)
    # image coordinates (y down) flip to y up
    np.testing.assert_allclose(normalize_landmarks(pts * [1, -1], y_down=True), n, atol=1e-12)
