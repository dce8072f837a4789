"""What the browser gets for perceptual retargeting (training.characters.ship) and the labels it is
made from (training.characters.labels): on small databases made here in the layout of
`npm run characters:db` (tests/test_characters_seed001.make_database)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("onnxruntime")

from common.character_labels import LabelsError, labels_path, write_labels  # noqa: E402
from recognition.canonical.labels import CANONICAL_LABELS  # noqa: E402
from recognition.retrieval.metrics import deepexpr_distances, geometry_scale, scaled_geometry  # noqa: E402
from tests.test_characters_seed001 import make_database  # noqa: E402
from training.characters import ship as sh  # noqa: E402
from training.characters.database import load_database  # noqa: E402
from training.characters.features import hcnn_outputs  # noqa: E402
from training.characters.labels import CONSTRUCTION, NETWORK, USER, entry_labels, training_labels, user_relabels  # noqa: E402
from training.characters.models import cache_key  # noqa: E402

JOY, SADNESS, FEAR = (CANONICAL_LABELS.index(x) for x in ("joy", "sadness", "fear"))
QUIET = lambda s: None  # noqa: E731


def _database(db) -> dict:
    return {"seed": db.manifest["seed"], "count": db.manifest["count"], "planVersion": db.manifest["version"]}


def test_relabels_override_construction_and_the_network_and_are_marked_as_the_users(tmp_path):
    db = load_database(make_database(tmp_path / "dbs", "toon"))
    data = tmp_path / "data"
    # Entry 1 is a key pose (anger by construction), 40 a random entry.
    write_labels(data, "toon", _database(db), {1: "joy", 40: "sadness"})
    relabels = user_relabels(db, data)
    assert relabels == {1: "joy", 40: "sadness"}

    y = training_labels(db, relabels)
    assert y[1] == JOY and y[40] == SADNESS and y[2] == db.label_indices()[2]
    assert (y >= 0).sum() == (db.label_indices() >= 0).sum() + 1  # the relabelled random entry trains too

    reads = np.full(len(db), FEAR)
    labels, sources = entry_labels(db, reads, relabels)
    assert (labels[1], sources[1]) == (JOY, USER) and (labels[40], sources[40]) == (SADNESS, USER)
    assert (labels[2], sources[2]) == (db.label_indices()[2], CONSTRUCTION)
    assert (labels[41], sources[41]) == (FEAR, NETWORK)
    # Probabilities work as reads too.
    assert (entry_labels(db, np.eye(7)[reads], relabels)[0] == labels).all()
    with pytest.raises(ValueError, match="3 network reads for 56 entries"):
        entry_labels(db, reads[:3], relabels)


def test_relabels_of_another_database_apply_nothing(tmp_path):
    db = load_database(make_database(tmp_path / "dbs", "toon"))
    data = tmp_path / "data"
    assert user_relabels(db, data) == {}  # no file: nothing relabelled
    write_labels(data, "toon", {**_database(db), "seed": db.manifest["seed"] + 1}, {40: "joy"})
    assert user_relabels(db, data) == {}
    assert (training_labels(db, {}) == db.label_indices()).all()


def test_a_damaged_labels_file_names_itself(tmp_path):
    db = load_database(make_database(tmp_path / "dbs", "toon"))
    path = labels_path(tmp_path / "data", "toon")
    path.parent.mkdir(parents=True)
    path.write_text("{not json")
    with pytest.raises(LabelsError, match=str(path)):
        user_relabels(db, tmp_path / "data")
    path.write_text(json.dumps({"format": "mimic.character-labels", "version": 1, "character": "toon", "database": _database(db), "relabels": {"3": "glee"}}))
    with pytest.raises(LabelsError, match=f"{path}.*'glee'"):
        user_relabels(db, tmp_path / "data")


def test_the_cache_key_changes_with_the_relabels(tmp_path):
    dbs = [load_database(make_database(tmp_path, n, seed=k)) for k, n in enumerate(("ann", "bob"))]
    keys = {cache_key(dbs, 0, "head", r) for r in ({}, {"ann": {40: "joy"}}, {"ann": {40: "fear"}}, {"bob": {40: "joy"}}, {"ann": {41: "joy"}})}
    assert len(keys) == 5
    assert cache_key(dbs, 0, "head", {"ann": {40: "joy"}}) == cache_key(dbs, 0, "head", {"ann": {40: "joy"}, "bob": {}})
    assert cache_key(dbs, 0, "head", {}) != cache_key(dbs, 0, "cnn", {})


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """Three small databases (ann's entry 40 without eq. 5), a user relabel of ann's, shipped once."""
    base = tmp_path_factory.mktemp("ship")
    root = base / "characters"
    for k, name in enumerate(("ann", "bob", "cy")):
        make_database(root, name, seed=k)
    entries = root / "ann" / "entries.jsonl"
    lines = entries.read_text().splitlines()
    e = json.loads(lines[40])
    e["eq5"] = None
    lines[40] = json.dumps(e)
    entries.write_text("\n".join(lines) + "\n")
    ann = load_database(root / "ann")
    write_labels(base / "data", "ann", _database(ann), {30: "joy", 2: "sadness"})
    out = base / "out"
    result = sh.ship(root, out, ["ann", "bob"], base / "data", log=QUIET)
    return root, out, base / "data", result


def _parse(json_path: Path) -> dict[str, np.ndarray]:
    """The binary read the way the format doc says, independently of ship.read_pack."""
    doc = json.loads(json_path.read_text())
    raw = (json_path.parent / doc["binary"]["file"]).read_bytes()
    assert len(raw) == doc["binary"]["bytes"] and hashlib.sha256(raw).hexdigest() == doc["binary"]["sha256"]
    sizes = {"uint8": 1, "uint16": 2, "float32": 4}
    arrays, at = {}, 0
    for a in doc["binary"]["arrays"]:
        assert at % 4 == 0
        n = int(np.prod(a["shape"])) * sizes[a["dtype"]]
        arrays[a["name"]] = np.frombuffer(raw[at:at + n], {"uint8": "u1", "uint16": "<u2", "float32": "<f4"}[a["dtype"]]).reshape(a["shape"])
        at += n + (-n % 4)
        assert raw[at - (-n % 4):at] == b"\0" * (-n % 4)
    assert at == len(raw)
    return arrays


def test_a_pack_parses_back_to_the_arrays_computed(shipped):
    root, out, data, result = shipped
    ann = load_database(root / "ann")
    doc = json.loads((out / "ann.pack.json").read_text())
    assert doc["format"] == "mimic.retarget-pack" and doc["version"] == 2 and doc["character"] == "ann"
    assert doc["database"] == {**_database(ann), "key": ann.manifest["key"]}
    assert doc["labels"] == list(CANONICAL_LABELS) and doc["labelSources"] == ["construction", "network", "user"]
    assert doc["entries"] == 55 and doc["featureDim"] == 7 and doc["expressionFeature"] == "decision" and doc["neutralEq5"] == list(ann.neutral_eq5)
    assert doc["alpha"] == result["packs"]["ann"]["alpha"] and doc["beta"] == round(1 - doc["alpha"], 1)
    assert set(doc["alphaTuning"]) == {f"{0.1 * i:.1f}" for i in range(11)}
    assert doc["networks"] == {"shared": result["networks"]["head"], "characterCnn": result["networks"]["cnn"]}
    assert [(a["name"], a["dtype"], a["shape"]) for a in doc["binary"]["arrays"]] == [
        ("index", "uint16", [55]), ("expression", "float32", [55, 7]), ("geometry", "float32", [55, 10]),
        ("controls", "uint8", [55, 12]), ("label", "uint8", [55]), ("labelSource", "uint8", [55])]

    arrays = _parse(out / "ann.pack.json")
    assert 40 not in arrays["index"] and len(arrays["index"]) == 55  # no eq. 5: left out
    # What the Python computes, again: the posterior through the shipped ONNX, the character CNN's reads.
    _, posterior = sh.onnx_outputs(out / sh.ONNX_FILE, hcnn_outputs(ann)[0])
    from training.characters.models import character_networks

    nets = character_networks([load_database(root / n) for n in ("ann", "bob", "cy")], cache_dir=root / "networks", log=QUIET, data_dir=data)
    expected = sh.pack_arrays(ann, posterior, sh._reads(ann, nets), {30: "joy", 2: "sadness"})
    for name, a in expected.items():
        assert arrays[name].dtype == a.dtype and (arrays[name] == a).all(), name
    assert np.allclose(arrays["expression"].sum(1), 1, atol=1e-5) and (arrays["expression"] >= 0).all()
    at = {int(i): k for k, i in enumerate(arrays["index"])}
    assert (arrays["label"][at[30]], arrays["labelSource"][at[30]]) == (JOY, USER)
    assert (arrays["label"][at[2]], arrays["labelSource"][at[2]]) == (SADNESS, USER)
    assert arrays["labelSource"][at[3]] == CONSTRUCTION and arrays["labelSource"][at[31]] == NETWORK
    assert np.abs(arrays["controls"] - ann.controls[arrays["index"]].astype(np.float64) * 255).max() <= 0.5
    assert result["packs"]["ann"]["sources"] == {"construction": 27, "network": 26, "user": 2}
    assert sh.read_pack(out / "ann.pack.json")[1]["geometry"].tobytes() == arrays["geometry"].tobytes()
    assert np.allclose(doc["geometryScale"], geometry_scale(arrays["geometry"].astype(np.float64)), rtol=1e-5) and min(doc["geometryScale"]) > 0
    from training.characters.retarget_eval import character_sides

    assert doc["geometryScale"] == list(character_sides(ann, nets)[0].scale)  # what α, β were chosen with


def test_the_onnx_matches_torch(shipped):
    root, out, data, _ = shipped
    from training.characters.models import head_only

    nets = head_only([load_database(root / n) for n in ("ann", "bob", "cy")], cache_dir=root / "networks", log=QUIET, data_dir=data)
    x = np.random.default_rng(0).normal(0.5, 0.5, (9, 256)).astype(np.float32)
    fc6, probs = sh.onnx_outputs(out / sh.ONNX_FILE, x)
    assert fc6.shape == (9, 64) and probs.shape == (9, 7)
    assert np.abs(fc6 - nets.expression_features(x)).max() < 1e-4
    assert np.abs(probs - nets.shared_probabilities(x)).max() < 1e-5 and np.allclose(probs.sum(1), 1, atol=1e-5)
    side = json.loads((out / (sh.ONNX_FILE + ".json")).read_text())
    assert side["sha256"] == hashlib.sha256((out / sh.ONNX_FILE).read_bytes()).hexdigest()
    assert side["bytes"] == (out / sh.ONNX_FILE).stat().st_size
    assert [i["name"] for i in side["inputs"]] == ["features"] and [o["name"] for o in side["outputs"]] == ["fc6", "probabilities"]
    assert side["verification"]["inputs_checked"] == 3 * 56 and max(side["verification"]["onnxruntime_vs_torch_max_abs"].values()) < 1e-4
    assert side["training"]["entries"]["ann"] == {"keyPoses": 28, "userRelabels": 2, "trainedOn": 29}
    assert set(side["training"]["databases"]) == {"ann", "bob", "cy"}


def test_sha256sums_lists_every_file_and_a_rerun_writes_the_same_bytes(shipped, tmp_path):
    root, out, data, _ = shipped
    lines = (out / sh.SUMS_FILE).read_text().splitlines()
    listed = dict(reversed(line.split("  ", 1)) for line in lines)
    assert sorted(listed) == sorted(p.name for p in out.iterdir() if p.name != sh.SUMS_FILE)
    assert sorted(listed) == ["MODEL_CARD_characters.md", "ann.pack.bin", "ann.pack.json", "bob.pack.bin", "bob.pack.json",
                              "shared_expression.onnx", "shared_expression.onnx.json"]
    for name, digest in listed.items():
        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == digest, name
    card = (out / sh.CARD_FILE).read_text()
    assert "| ann | 55 |" in card and "python -m training.characters.ship" in card
    again = tmp_path / "again"
    sh.ship(root, again, ["ann", "bob"], data, log=QUIET)  # the networks come from the cache
    assert (again / sh.SUMS_FILE).read_text() == (out / sh.SUMS_FILE).read_text()


def test_the_browser_vectors_follow_the_reference_metrics(shipped):
    _, out, _, _ = shipped
    v = sh.build_vectors(out, "ann", ("bob",), entries=20, n_queries=3)
    assert v["pack"]["character"] == "ann" and len(v["database"]) == 20
    assert len(v["cases"]) == 3 * 2 + ((v["pack"]["alpha"], v["pack"]["beta"]) not in ((0.0, 1.0), (1.0, 0.0))) + 1
    _check_vectors(v)


def test_the_committed_retarget_vectors_follow_the_reference_metrics():
    if not sh.VECTORS_FILE.is_file():
        pytest.skip(f"{sh.VECTORS_FILE} not written yet ({sh.VECTORS_GENERATOR})")
    v = json.loads(sh.VECTORS_FILE.read_text())
    assert v["format"] == sh.VECTORS_FORMAT and len(v["database"]) == sh.VECTOR_ENTRIES and len(v["cases"]) >= 2 * sh.VECTOR_QUERIES
    _check_vectors(v)


def _check_vectors(v: dict) -> None:
    expr, geo = np.array([e["expression"] for e in v["database"]]), np.array([e["geometry"] for e in v["database"]])
    assert expr.shape[1] == 7 and geo.shape[1] == 10
    scale = np.array(v["pack"]["geometryScale"])
    tol = v["tolerance"]
    for c in v["cases"]:
        qe, qg = np.array(c["query"]["expression"]), np.array(c["query"]["geometry"])
        for key, phi in (("expect", deepexpr_distances(qe, qg, expr, geo, c["alpha"], c["beta"])),
                         ("expectScaled", deepexpr_distances(qe, scaled_geometry(qg, scale), expr, scaled_geometry(geo, scale), c["alpha"], c["beta"]))):
            want = c[key]
            assert np.allclose(phi, want["distances"], rtol=tol["rel"], atol=tol["abs"]), (c["name"], key)
            best = want["best"]
            assert int(np.argmin(phi)) == best and v["database"][best]["index"] == want["bestIndex"]
            assert abs(phi[best] - want["phi"]) <= tol["abs"] + tol["rel"] * abs(want["phi"])
