"""GET /api/canonical-models: user-trained canonical networks in the data folder (listing, files, bad files)."""

from __future__ import annotations

import hashlib
import json

import pytest

from tests.server_kit import api_client

from common.model_install import install_model, models_dir
from server.app import create_app
from server.settings import Settings

ONNX = b"\x08\x07fake-onnx-bytes" * 50
LABELS = ["anger", "disgust", "fear", "joy", "neutral", "sadness", "surprise"]


def sidecar(model_id: str = "my-cnn", name: str = "My CNN") -> dict:
    return {
        "format": "mimic.canonical-model", "version": 1, "id": model_id, "name": name, "file": f"{model_id}.onnx",
        "labels": LABELS, "output": "probabilities",
        "input": {"name": "image", "shape": ["batch", 1, 100, 100], "layout": "NCHW", "range": "grey / 255", "crop": "aligned"},
    }


@pytest.fixture
def settings(tmp_path):
    dist = tmp_path / "dist"
    dist.mkdir()
    (dist / "index.html").write_text("<!doctype html>")
    return Settings(data_dir=tmp_path / "data", web_dist=dist)


@pytest.fixture
def client(settings):
    with api_client(create_app(settings)) as client:
        yield client


def test_empty_folder_lists_nothing(client):
    r = client.get("/api/canonical-models")
    assert r.status_code == 200 and r.json() == {"models": [], "problems": []}


def test_installed_model_is_listed_with_its_input_spec_and_served(client, settings):
    install_model(settings.data_dir, ONNX, sidecar())
    body = client.get("/api/canonical-models").json()
    assert body["problems"] == []
    (m,) = body["models"]
    assert m["id"] == "my-cnn" and m["name"] == "My CNN" and m["labels"] == LABELS
    assert m["input"] == {"name": "image", "shape": ["batch", 1, 100, 100], "layout": "NCHW", "range": "grey / 255", "crop": "aligned"}
    assert m["outputName"] == "probabilities" and m["sha256"] == hashlib.sha256(ONNX).hexdigest()
    f = client.get(m["url"])
    assert f.status_code == 200 and f.content == ONNX
    assert f.headers["content-type"] == "application/octet-stream"


def test_bad_files_are_reported_and_do_not_hide_good_ones(client, settings):
    install_model(settings.data_dir, ONNX, sidecar("good", "Good"))
    folder = models_dir(settings.data_dir)
    (folder / "broken.onnx.json").write_text("{not json")
    (folder / "nolabels.onnx.json").write_text(json.dumps({**sidecar("nolabels"), "labels": []}))
    (folder / "orphan.onnx").write_bytes(ONNX)
    install_model(settings.data_dir, ONNX, sidecar("changed", "Changed"))
    (folder / "changed.onnx").write_bytes(ONNX + b"tampered")
    (folder / "gone.onnx.json").write_text(json.dumps({**sidecar("gone"), "sha256": "0" * 64}))
    body = client.get("/api/canonical-models").json()
    assert [m["id"] for m in body["models"]] == ["good"]
    problems = {p["file"]: p["message"] for p in body["problems"]}
    assert "not readable JSON" in problems["broken.onnx.json"]
    assert "labels" in problems["nolabels.onnx.json"]
    assert "no sidecar" in problems["orphan.onnx"]
    assert "sha256 differs" in problems["changed.onnx"]
    assert "gone.onnx is missing" in problems["gone.onnx.json"]
    # A model that is not offered is not served either; the message says where to look.
    r = client.get("/api/canonical-models/changed/model")
    assert r.status_code == 404 and "GET /api/canonical-models" in r.json()["detail"]


def test_unknown_or_malformed_id_is_a_404_or_422_with_a_message(client):
    r = client.get("/api/canonical-models/nope/model")
    assert r.status_code == 404 and "nope" in r.json()["detail"]
    r = client.get("/api/canonical-models/..%2Fsecret/model")
    assert r.status_code in (404, 422)


def test_install_refuses_an_invalid_sidecar(settings):
    with pytest.raises(ValueError):
        install_model(settings.data_dir, ONNX, {**sidecar(), "id": "../escape"})
    assert not models_dir(settings.data_dir).exists() or not any(models_dir(settings.data_dir).iterdir())
