"""The light rig regressor (training/characters/regressor.py): the retrieval targets it learns are
§3.2's pick, the shipped file reads back as written, ONNX agrees with the reference, and the
vectors the browser is pinned to are current."""

from __future__ import annotations

import numpy as np
import pytest

from training.characters import regressor_vectors
from training.characters.regressor import (
    EXPRESSION_CANDIDATES, Frames, PackView, RegressorError, forward, inputs, read_regressor, retrieval_targets, train, write_regressor,
)


def test_vectors_are_current():
    assert regressor_vectors.OUTPUT.read_text() == regressor_vectors.render(regressor_vectors.build_vectors()), f"run {regressor_vectors.GENERATOR}"


def _pack(rng, n=200, c=6) -> PackView:
    expression = rng.dirichlet(np.ones(7) * 0.3, n)
    return PackView("test", [f"c{k}" for k in range(c)], np.full(10, 0.5), expression, rng.normal(0, 1, (n, 10)), rng.uniform(0, 1, (n, c)), "ab" * 32)


def _frames(rng, n=300) -> Frames:
    return Frames(rng.normal(0, 0.5, (n, 10)), rng.dirichlet(np.ones(7) * 0.3, n), ["clip"] * n, np.arange(n) * 33.3)


def test_the_target_is_the_geometric_nearest_among_the_thirty_nearest_by_expression():
    rng = np.random.default_rng(1)
    pack, frames = _pack(rng), _frames(rng, 20)
    controls, entries = retrieval_targets(pack, frames)
    for i in range(len(frames)):
        p, q = frames.expression[i], pack.expression
        m = 0.5 * (p + q)
        kl = lambda a, b: np.sum(np.where(a > 0, a * np.log(np.maximum(a, 1e-300) / np.maximum(b, 1e-300)), 0), axis=-1)  # noqa: E731
        js = np.sqrt(np.maximum(0, 0.5 * kl(p, m) + 0.5 * kl(q, m)))
        near = np.argsort(js)[:EXPRESSION_CANDIDATES]
        geo = np.sqrt(np.mean((frames.geometry[i] / 0.5 - pack.scaled[near]) ** 2, axis=1))
        assert entries[i] == near[np.argmin(geo)]
        assert np.array_equal(controls[i], pack.controls[entries[i]])


def test_a_trained_regressor_beats_a_constant_guess_on_frames_it_never_saw_and_reads_back(tmp_path):
    rng = np.random.default_rng(2)
    pack = _pack(rng, n=12)

    def near_entries(n):
        # A performer's frames resemble some entries: noisy copies of them (a learnable mapping).
        pick = rng.integers(0, 12, n)
        e = 0.8 * pack.expression[pick] + 0.2 * rng.dirichlet(np.ones(7), n)
        return Frames(pack.scaled[pick] * 0.5 + rng.normal(0, 0.05, (n, 10)), e, ["clip"] * n, np.arange(n) * 33.3)

    seen, unseen = near_entries(600), near_entries(200)
    y, _ = retrieval_targets(pack, seen)
    y_new, _ = retrieval_targets(pack, unseen)
    trained = train(inputs(pack, seen), y, epochs=60, log=None)
    err = np.abs(forward(trained.layers, inputs(pack, unseen)) - y_new).mean()
    constant = np.abs(y.mean(0) - y_new).mean()
    assert err < 0.9 * constant
    write_regressor(tmp_path, pack, trained, {"note": "test"})
    doc, layers = read_regressor(tmp_path / "test.regressor.json")
    assert doc["controlNames"] == pack.control_names and doc["pack"]["binarySha256"] == pack.key
    x = inputs(pack, unseen)
    assert np.array_equal(forward(layers, x), forward(trained.layers, x))
    (tmp_path / "test.regressor.bin").write_bytes(b"\0" * 16)
    with pytest.raises(RegressorError, match="sha256"):
        read_regressor(tmp_path / "test.regressor.json")


def test_the_onnx_export_computes_the_same_controls(tmp_path):
    from training.characters.regressor import export_onnx

    rng = np.random.default_rng(3)
    layers = [(rng.normal(0, 0.2, (16, 17)).astype(np.float32), rng.normal(0, 0.1, 16).astype(np.float32)),
              (rng.normal(0, 0.2, (4, 16)).astype(np.float32), rng.normal(0, 0.1, 4).astype(np.float32))]
    assert export_onnx(layers, tmp_path / "r.onnx") < 1e-5
