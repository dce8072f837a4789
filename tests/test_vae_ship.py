"""The shipped semantic face model (models/face, ``python -m training.vae.ship``): its files match
SHA256SUMS, vae.json and the web manifest; it decodes a face; and on freshly generated held-out
synthetic identities the shipped ONNX VAE beats the shipped linear baseline, as its card says."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

import numpy as np
import pytest

from training.vae.evaluate import per_vertex_mm
from training.vae.ship import CARD_FILE, LINEAR_FILE, SHIPPED, SUMS_FILE

ROOT = Path(__file__).resolve().parents[1]
FACE = ROOT / "models" / "face"
MANIFEST = ROOT / "web" / "src" / "models" / "manifest.ts"
ort = pytest.importorskip("onnxruntime")


def sums() -> dict[str, str]:
    out = {}
    for line in (FACE / SUMS_FILE).read_text().splitlines():
        digest, name = line.split("  ")
        out[name] = digest
    return out


@pytest.fixture(scope="module")
def meta():
    return json.loads((FACE / "vae.json").read_text())


def test_every_file_matches_sha256sums_and_vae_json(meta):
    listed = sums()
    assert set(listed) == {p.name for p in FACE.iterdir() if p.is_file()} - {SUMS_FILE}
    for name, digest in listed.items():
        assert hashlib.sha256((FACE / name).read_bytes()).hexdigest() == digest, name
    for part in ("identity_encoder", "expression_encoder", "decoder", "landmark_model"):
        assert listed[meta["models"][part]["file"]] == meta["models"][part]["sha256"]
    assert listed[LINEAR_FILE] == meta["linear"]["sha256"]
    assert sum((FACE / n).stat().st_size for n in listed) < 8 * 1024**2  # small enough to commit


def test_the_web_manifest_names_the_shipped_files(meta):
    text = MANIFEST.read_text()
    listed = sums()
    assert f"sha256: '{listed['vae.json']}'" in text, "update MODELS.semanticFace in web/src/models/manifest.ts"
    for name in ("identity_encoder.onnx", "expression_encoder.onnx", "decoder.onnx", "landmark_model.onnx", LINEAR_FILE):
        assert re.search(rf"'{re.escape(name)}': '{listed[name]}'", text), f"update SEMANTIC_FACE_FILES[{name!r}]"


def test_card_and_vae_json_tell_the_same_story(meta):
    card = (FACE / CARD_FILE).read_text()
    ev = meta["evaluation"]
    assert ev["vae_beats_linear"] and ev["vae_mm"] < ev["linear_mm"]
    assert f"VAE {ev['vae_mm']:.3f}" in card and f"linear blendshape model {ev['linear_mm']:.3f}" in card
    assert "synthetic data only" in card and "python -m training.vae.ship --out models/face" in card
    assert meta["config"]["n_id"] == SHIPPED.n_id and meta["config"]["train_identities"] == SHIPPED.train_identities
    assert meta["linear"]["shape"] == [52, 1404] and meta["linear"]["bytes"] == 52 * 1404 * 4


def test_shipped_onnx_beats_shipped_linear_on_new_held_out_identities(meta):
    """20 identities the model never saw (another seed than training and evaluation)."""
    from training.vae.synthetic import generate

    test = generate(20, 6, seed=424242, name_prefix="fresh")
    sess = {n: ort.InferenceSession(str(FACE / m["file"]), providers=["CPUExecutionProvider"])
            for n, m in meta["models"].items()}
    neutrals = test.neutrals[test.identity].reshape(len(test.identity), -1).astype(np.float32)
    z_id = sess["identity_encoder"].run(None, {"neutral": neutrals})[0]
    z_exp = sess["expression_encoder"].run(None, {"weights": test.weights.astype(np.float32)})[0]
    vae = sess["decoder"].run(None, {"z_id": z_id, "z_exp": z_exp})[0].reshape(test.meshes.shape)
    deltas = np.frombuffer((FACE / LINEAR_FILE).read_bytes(), dtype="<f4").reshape(52, 468, 3).astype(np.float64)
    w = test.weights.copy()
    w[:, 0] = 0.0
    linear = test.neutrals[test.identity] + np.einsum("bk,kvc->bvc", w, deltas)
    expr = np.array([n != "neutral" for n in test.expression_names])
    e_vae = per_vertex_mm(vae, test.meshes)[expr].mean()
    e_lin = per_vertex_mm(linear, test.meshes)[expr].mean()
    assert e_vae < e_lin, (e_vae, e_lin)
    assert e_vae < 0.45  # the card's 0.325 mm on its own held-out identities, with room for another draw
    # the reference decodes to itself through the identity code and zero blendweights (< 0.5 mm)
    ref = np.asarray(meta["reference"], dtype=np.float32)[None]
    zi = sess["identity_encoder"].run(None, {"neutral": ref})[0]
    ze = sess["expression_encoder"].run(None, {"weights": np.zeros((1, 52), np.float32)})[0]
    out = sess["decoder"].run(None, {"z_id": zi, "z_exp": ze})[0]
    assert per_vertex_mm(out.reshape(1, 468, 3), ref.reshape(1, 468, 3))[0] < 0.5
