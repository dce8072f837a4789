"""Seed 001's Python side (training/characters): reading an expression database, training and
measuring the character networks, and scoring a retargeting — on small databases made here in
the same layout `npm run characters:db` writes (that command's renders are tested in e2e)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

torch = pytest.importorskip("torch")
Image = pytest.importorskip("PIL.Image")

from recognition.canonical.labels import CANONICAL_LABELS  # noqa: E402
from recognition.evaluation.canonical import canonical_video_expressions  # noqa: E402
from recognition.evaluation.networks import resolve_network  # noqa: E402
from training.characters import retarget_eval as rt  # noqa: E402
from training.characters.database import DatabaseError, database_names, load_database  # noqa: E402
from training.characters.train import run as train_run  # noqa: E402

EQ5 = 10
CONTROLS = 12


FACEAPI = resolve_network("faceapi").browser_id
JOYFUL = [0.1, 0.05, 0.05, 0.05, 0.6, 0.05, 0.1]

def _crop(label: int | None, rng) -> np.ndarray:
    """A face-ish picture whose expression is drawn as a bar at a label-dependent height."""
    img = np.full((112, 112, 3), 140, np.uint8)
    img[20:92, 26:86] = (90, 200, 160)
    if label is not None:
        y = 24 + 9 * label
        img[y:y + 6, 34:78] = 20
    return np.clip(img.astype(int) + rng.integers(-6, 7, img.shape), 0, 255).astype(np.uint8)


def make_database(root: Path, name: str, count: int = 56, seed: int = 0, **manifest_overrides) -> Path:
    rng = np.random.default_rng(seed)
    d = root / name
    (d / "crops").mkdir(parents=True)
    neutral = rng.uniform(5, 20, EQ5)
    lines = []
    for i in range(count):
        key = i < count // 2
        label = CANONICAL_LABELS[i % 7] if key else None
        li = None if label is None else CANONICAL_LABELS.index(label)
        Image.fromarray(_crop(li, rng)).save(d / "crops" / f"{i:05d}.png")
        eq5 = neutral * (1 + (0.1 * (li or 0) if li is not None else rng.uniform(-0.2, 0.2)) + rng.normal(0, 0.01, EQ5))
        lines.append(json.dumps({"index": i, "kind": "key" if key else "random", "label": label, "labelSource": "construction" if key else None,
                                 "intensity": 1 if key else None, "controls": rng.uniform(0, 1, CONTROLS).round(4).tolist(),
                                 "eq5": eq5.round(4).tolist(), "crop": f"crops/{i:05d}.png"}))
    (d / "entries.jsonl").write_text("\n".join(lines) + "\n")
    manifest = {"format": "mimic.character-database", "version": 1, "character": name, "seed": seed, "count": count, "key": f"k{name}{seed}{count}",
                "controlNames": [f"c{k}" for k in range(CONTROLS)], "eq5Names": [f"m{k}" for k in range(EQ5)], "crop": {"size": 112, "kind": "padded-box"},
                "neutral": {"eq5": neutral.round(4).tolist()}, "entries": "entries.jsonl", "complete": True, **manifest_overrides}
    (d / "database.json").write_text(json.dumps(manifest))
    return d


def test_a_database_reads_back_with_its_labels_crops_and_measurements(tmp_path):
    db = load_database(make_database(tmp_path, "toon"))
    assert len(db) == 56 and db.controls.shape == (56, CONTROLS) and db.eq5.shape == (56, EQ5)
    assert db.labels[:7] == list(CANONICAL_LABELS) and db.labels[28:] == [None] * 28
    assert db.label_sources[0] == "construction" and db.label_sources[30] is None
    assert (db.label_indices()[:7] == np.arange(7)).all() and (db.label_indices()[28:] == -1).all()
    crops = db.crops([0, 5])
    assert crops.shape == (2, 112, 112, 3) and crops.dtype == np.uint8


@pytest.mark.parametrize("breakage, message", [
    (lambda d: (d / "database.json").unlink(), "holds no expression database .* npm run characters:db -- --character toon"),
    (lambda d: (d / "database.json").write_text("{nope"), "not JSON"),
    (lambda d: _edit(d, complete=False), "incomplete"),
    (lambda d: _edit(d, version=9), "version 9, this code reads version 1"),
    (lambda d: _edit(d, count=99), "56 entries, database.json says 99"),
    (lambda d: (d / "entries.jsonl").write_text((d / "entries.jsonl").read_text().replace('"label": "joy"', '"label": "glee"')), "'glee' is not a canonical expression"),
])
def test_a_broken_database_says_what_is_wrong_and_how_to_remake_it(tmp_path, breakage, message):
    d = make_database(tmp_path, "toon")
    breakage(d)
    with pytest.raises(DatabaseError, match=message):
        load_database(d)


def test_only_finished_databases_are_listed(tmp_path):
    make_database(tmp_path, "toon")
    make_database(tmp_path, ".toon-half")  # what an interrupted run leaves before its rename
    (tmp_path / "networks").mkdir()
    assert database_names(tmp_path) == ["toon"]
    assert database_names(tmp_path / "absent") == []


def test_an_unreadable_crop_is_reported_by_file(tmp_path):
    d = make_database(tmp_path, "toon")
    (d / "crops" / "00003.png").write_bytes(b"not a png")
    with pytest.raises(DatabaseError, match="00003.png: not a readable PNG"):
        load_database(d).crops([3])


def _edit(d: Path, **changes):
    m = json.loads((d / "database.json").read_text())
    m.update(changes)
    (d / "database.json").write_text(json.dumps(m))


@pytest.fixture(scope="module")
def three_characters(tmp_path_factory):
    root = tmp_path_factory.mktemp("characters")
    for k, name in enumerate(("ann", "bob", "cy")):
        make_database(root, name, count=112, seed=k)
    return root


def test_training_reports_held_out_renders_and_each_character_left_out(three_characters):
    r = train_run(["ann", "bob", "cy"], head_epochs=20, cnn_epochs=15, batch=16, root=three_characters, log=lambda s: None)
    assert r["key_poses"] == {"ann": 56, "bob": 56, "cy": 56}
    for net in ("shared", "character_cnn"):
        assert set(r["held_out_renders"][net]) == {"ann", "bob", "cy"}
        assert set(r["leave_one_character_out"][net]) == {"ann", "bob", "cy"}
        for v in [*r["held_out_renders"][net].values(), *r["leave_one_character_out"][net].values()]:
            assert 0 <= v["accuracy"] <= 1
    # The expression is drawn the same way on every synthetic character: the character CNN learns it
    # well past chance (1/7), also on a character it never saw.
    assert np.mean([v["accuracy"] for v in r["leave_one_character_out"]["character_cnn"].values()]) > 0.5


def _queries(rng, n_per_label=3):
    qs = []
    for subject in ("sam", "tess"):
        for li, label in enumerate(CANONICAL_LABELS):
            for _ in range(n_per_label):
                p = np.full(7, 0.02)
                p[li] = 0.88
                qs.append({"source": f"{subject}-{label}", "subject": subject, "label": label, "eq5": (10 * (1 + 0.1 * li) + rng.normal(0, 0.05, EQ5)).tolist(),
                           "cnn": rng.random(256).tolist(), "probabilities": p.tolist(), "expression": p.tolist(), "blendshapes": {}})
    return qs


def test_scoring_a_retargeting_gives_every_number_the_issue_asks_for(three_characters, tmp_path):
    rng = np.random.default_rng(1)
    queries = _queries(rng)
    geo = tmp_path / "geometric"
    geo.mkdir()
    for i, q in enumerate(queries):
        Image.fromarray(_crop(CANONICAL_LABELS.index(q["label"]), rng)).save(geo / f"{i:05d}.png")
    r = rt.score(queries, "ann", geo, root=three_characters, log=lambda s: None)
    assert r["expression_feature"] == "decision" and set(r["variants"]) == {"fc6"}
    for result in (r, r["variants"]["fc6"]):
        assert result["alpha"] in rt.ALPHAS and result["beta"] == round(1 - result["alpha"], 1)
        assert set(result["per_label"]) == set(CANONICAL_LABELS)
        for s in [result["overall"], *result["per_label"].values()]:
            assert set(s["retrieval_score"]) == {"geometric", "expression", "deepexpr"}
            assert set(s["fidelity"]) == {"geometric", "perceptual"}
            assert all(0 <= v <= 1 for v in [*s["retrieval_score"].values(), *s["fidelity"].values()])
        assert result["overall"]["frames"] == len(queries)
    # The geometry of these queries is the database's (10 % per label index): geometry alone ranks
    # the right expression's entries near the top.
    assert r["overall"]["retrieval_score"]["geometric"] < 0.2
    # The decided expressions name the expression: retrieval by them is near perfect on these characters.
    assert r["overall"]["retrieval_score"]["expression"] < r["overall"]["retrieval_score"]["geometric"] + 0.2
    # The geometric renders show each query's expression, and the character CNN reads them.
    assert r["overall"]["fidelity"]["geometric"] > 0.5

    with pytest.raises(rt.RetargetEvalError, match="no expression database for 'zed'"):
        rt.score(queries, "zed", geo, root=three_characters, log=lambda s: None)
    with pytest.raises(rt.RetargetEvalError, match=f"{len(queries) - 1} geometric renders for {len(queries)} queries"):
        (geo / f"{len(queries) - 1:05d}.png").unlink()
        rt.score(queries, "ann", geo, root=three_characters, log=lambda s: None)
    with pytest.raises(rt.RetargetEvalError, match="has no expression: prepare the queries again"):
        rt.score([{**q, "expression": None} for q in queries], "ann", geo, root=three_characters, log=lambda s: None)


def test_choosing_the_weights_needs_two_other_characters(three_characters):
    with pytest.raises(rt.RetargetEvalError, match="needs two other characters"):
        rt.choose_weights([load_database(three_characters / "bob")], nets=None)


def test_prepare_takes_every_image_and_every_fifth_frame_of_an_interval(tmp_path):
    for name in ("n.png", "j.png"):
        Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(tmp_path / name)
    (tmp_path / "clip.mp4").write_bytes(b"")
    (tmp_path / "m.csv").write_text("path,label,role,subject,start_s,end_s\nn.png,neutral,test,sam,,\nj.png,joy,test,sam,,\nclip.mp4,surprise,test,sam,1.0,2.0\nclip.mp4,smile,test,sam,3.0,4.0\n")
    rec = lambda t, face=1: json.dumps({"timestampMs": t, "faceCount": face, "features": {"eq5": [1.0] * EQ5, "cnn": [0.5] * 256},  # noqa: E731
                                        "canonical": {"network": FACEAPI, "labels": list(CANONICAL_LABELS), "probabilities": JOYFUL}, "blendshapes": {"jawOpen": 0.1}})
    files = {}
    for name, lines in (("n.png", [rec(0)]), ("j.png", [rec(0, face=0)]), ("clip.mp4", [rec(t) for t in range(0, 5000, 100)])):
        f = tmp_path / f"{name}.jsonl"
        f.write_text("\n".join(lines) + "\n")
        files[str(tmp_path / name)] = str(f)
    assert rt.plan(tmp_path / "m.csv") == sorted(str(tmp_path / n) for n in ("clip.mp4", "j.png", "n.png"))
    q = rt.prepare(tmp_path / "m.csv", files)
    # The neutral image, no joy (no face found), frames 1.0-1.9 s of the clip every fifth (1.0, 1.5);
    # "smile" is not a canonical expression.
    assert [x["label"] for x in q] == ["neutral", "surprise", "surprise"]
    assert [x["source"] for x in q[1:]] == ["clip.mp4@1000", "clip.mp4@1500"]
    # Each query carries the app's expression over the seven: a still the network's own answer, a
    # video frame its smoothed posterior as the app decides it (recognition.classify.decision).
    assert q[0]["expression"] == pytest.approx(JOYFUL) and not q[0]["calibrated"]
    smoothed = [e.posterior for e in canonical_video_expressions([np.array(JOYFUL)] * 50)]
    assert q[1]["expression"] == pytest.approx(list(smoothed[10])) and q[2]["expression"] == pytest.approx(list(smoothed[15]))
    assert q[2]["expression"][CANONICAL_LABELS.index("joy")] > q[1]["expression"][CANONICAL_LABELS.index("joy")]  # the HMM warms up
    (tmp_path / "m2.csv").write_text("path,label,role,subject,start_s,end_s\nj.png,joy,test,sam,,\n")
    with pytest.raises(rt.RetargetEvalError, match="sam have no neutral test row"):
        rt.plan(tmp_path / "m2.csv")
    (tmp_path / "m3.csv").write_text("path,label,role,subject,start_s,end_s\nn.png,neutral,test,sam,,\nclip.mp4,wink,train,sam,0.0,1.0\n")
    with pytest.raises(rt.RetargetEvalError, match="subject sam trains wink, which are not canonical expressions"):
        rt.plan(tmp_path / "m3.csv")
