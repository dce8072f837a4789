"""The canonical and blended recognisers of ``npm run eval`` on small hand-made analyses, the
Python reference of the canonical smoothing and blend (recognition/canonical) and its shared
vectors, and the errors a user gets for missing probabilities or a bad --canonical."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from recognition.canonical import CANONICAL_LABELS, blend_with_canonical, decide_canonical_frame, initial_canonical_smoother, smooth_canonical
from recognition.canonical import vectors as canonical_vectors
from recognition.evaluation.canonical import BLEND_GRID, decode_canonical_video
from recognition.evaluation.networks import NetworkError, resolve_network
from recognition.evaluation.run import analysis_name, main

HEADER = "path,label,role,subject,start_s,end_s\n"
FPS = 30
# eq5-like features per label (10 values); joy and surprise share one when ``ambiguous``.
CENTRES = {"neutral": 0.0, "joy": 3.0, "surprise": -3.0, "anger": 1.5}


def _onehot(label: str, sharp: float, rng) -> list[float]:
    """Network probabilities peaked on ``label`` (Dirichlet noise, in the app's label order)."""
    alpha = np.ones(len(CANONICAL_LABELS))
    alpha[CANONICAL_LABELS.index(label)] += sharp
    return [round(float(v), 6) for v in rng.dirichlet(alpha)]


def write_video(path, segments, end_s, *, network="face-expression", says=None, sharp=40.0, ambiguous=False,
                features=True, seed=0, no_face=()):
    """An analysis of a video: per frame features clustered by the scripted label and network
    probabilities peaked on ``says(label)`` (default the label itself). ``no_face``: [a, b) spans
    without a face (no features, canonical null)."""
    rng = np.random.default_rng(seed)
    lines = []
    for i in range(int(round(end_s * FPS))):
        t = i / FPS
        label = next((lab for lab, s, e in segments if s <= t < e), "neutral")
        rec = {"frame": i, "timestampMs": round(t * 1000, 3)}
        face = not any(a <= t < b for a, b in no_face)
        if features:
            c = CENTRES["joy"] if ambiguous and label == "surprise" else CENTRES[label]
            rec["features"] = {"eq5": (np.full(10, c) + rng.normal(0, 0.3, 10)).round(6).tolist()} if face else {"error": "no face"}
        if network is not None:
            said = says(label) if says else label
            rec["canonical"] = {"network": network, "labels": list(CANONICAL_LABELS), "probabilities": _onehot(said, sharp, rng)} if face else None
        lines.append(json.dumps(rec))
    path.write_text("\n".join(lines) + "\n")


def write_still(path, predicted, *, network="face-expression", face=True, seed=0):
    rng = np.random.default_rng(seed)
    rec = {"frame": 0, "timestampMs": 0, "features": {"eq5": (np.full(10, CENTRES.get(predicted, 0.0)) + rng.normal(0, 0.3, 10)).round(6).tolist()}}
    rec["canonical"] = {"network": network, "labels": list(CANONICAL_LABELS), "probabilities": _onehot(predicted, 40.0, rng)} if face else None
    path.write_text(json.dumps(rec) + "\n")


def manifest(tmp_path, rows):
    for r in rows:
        (tmp_path / r.split(",")[0]).touch()
    m = tmp_path / "m.csv"
    m.write_text(HEADER + "\n".join(rows) + "\n")
    return m


@pytest.fixture()
def analyses(tmp_path):
    d = tmp_path / "analyses"
    d.mkdir()
    return d


def _score(argv, capsys):
    code = main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


# ---------------------------------------------------------------- reference and vectors


def test_vectors_file_is_what_the_generator_writes() -> None:
    committed = canonical_vectors.OUTPUT.read_text()
    assert committed == canonical_vectors.render(canonical_vectors.build_vectors()), (
        "tests/vectors/canonical_recogniser.v1.json differs from a regeneration: run python -m recognition.canonical.vectors")


def test_smoothing_holds_off_a_one_frame_spike_and_follows_a_held_expression() -> None:
    rng = np.random.default_rng(1)
    frames = [_onehot("neutral", 20, rng) for _ in range(5)] + [_onehot("fear", 60, rng)] + [_onehot("neutral", 20, rng) for _ in range(5)]
    assert set(decode_canonical_video([np.array(p) for p in frames])) == {"neutral"}
    held = [_onehot("neutral", 20, rng)] * 3 + [_onehot("joy", 20, rng) for _ in range(10)]
    labels = decode_canonical_video([np.array(p) for p in held])
    assert labels[-1] == "joy" and labels[3] == "neutral"  # the prior delays the switch by a frame or more
    # No face: nothing decided, the state carried over.
    assert decode_canonical_video([None, np.array(held[-1])]) == [None, "neutral"]


def test_a_still_is_the_network_thresholded() -> None:
    p = np.zeros(7)
    p[CANONICAL_LABELS.index("surprise")] = 0.6
    p[0] = 0.4
    assert decide_canonical_frame(p) == "surprise"
    p[CANONICAL_LABELS.index("surprise")], p[CANONICAL_LABELS.index("joy")] = 0.45, 0.15
    assert decide_canonical_frame(p) == "neutral"  # the top expression does not clear 0.5
    with pytest.raises(ValueError, match="7 probabilities"):
        decide_canonical_frame([0.5, 0.5])
    with pytest.raises(ValueError, match="finite"):
        smooth_canonical(initial_canonical_smoother(), [np.nan] * 7)


def test_blend_weights_move_between_the_set_and_the_network() -> None:
    labels = ["neutral", "joy", "tongue out", "surprise"]
    custom = np.array([0.1, 0.6, 0.1, 0.2])
    network = np.zeros(7) + 0.01
    network[CANONICAL_LABELS.index("surprise")] = 0.94
    p0, l0 = blend_with_canonical(labels, custom, CANONICAL_LABELS, network, 0.0)
    p1, l1 = blend_with_canonical(labels, custom, CANONICAL_LABELS, network, 1.0)
    assert np.allclose(p0, custom) and l0 == "joy"
    assert l1 == "surprise" and p1[2] > p1[1]  # "tongue out" keeps its own posterior; joy takes the network's 0.01
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        blend_with_canonical(labels, custom, CANONICAL_LABELS, network, 1.5)


# ---------------------------------------------------------------- canonical subjects


def test_images_give_accuracy_and_a_confusion_matrix(tmp_path, analyses, capsys) -> None:
    stills = [("a.png", "joy", "joy"), ("b.png", "anger", "joy"), ("c.png", "surprise", "surprise"), ("d.png", "neutral", "neutral")]
    rows = [f"{f},{truth},test,cam,," for f, truth, _ in stills] + ["e.png,sadness,test,cam,,"]
    m = manifest(tmp_path, rows)
    for i, (f, _, said) in enumerate(stills):
        write_still(analyses / analysis_name(tmp_path / f, "faceapi"), said, seed=i)
    write_still(analyses / analysis_name(tmp_path / "e.png", "faceapi"), "sadness", face=False)
    out_json = tmp_path / "r.json"
    code, out, err = _score(["score", str(m), "--analyses", str(analyses), "--json", str(out_json)], capsys)
    assert code == 0, err
    assert "Subject cam (canonical recogniser: face-api, HMM-smoothed); 0 video(s), 5 image(s)" in out
    assert "images: accuracy 0.60 (3/5)" in out
    assert "truth \\ predicted" in out and "no face" in out
    s = json.loads(out_json.read_text())["per_subject"]["cam"]
    assert s["recogniser"] == "canonical" and s["network"] == "face-api"
    conf = s["confusion"]
    assert conf["labels"] == sorted(CANONICAL_LABELS)  # all seven, even those nothing was labelled or called
    row = dict(zip(conf["labels"], conf["matrix"][conf["labels"].index("anger")]))
    assert row["joy"] == 1 and sum(row.values()) == 1
    assert conf["no_prediction"] == {"sadness": 1}


def test_a_video_is_smoothed_and_scored_by_intervals(tmp_path, analyses, capsys) -> None:
    truth = [("joy", 1.0, 2.5), ("surprise", 3.5, 5.0), ("anger", 6.0, 7.5)]
    m = manifest(tmp_path, [f"v.mp4,{lab},test,cam,{s},{e}" for lab, s, e in truth])
    # The network misses anger (calls it neutral) and sees joy where there is none (8.0-8.6 s);
    # two seconds without a face follow, which decide nothing.
    false_joy = ("joy", 8.0, 8.6)
    write_video(analyses / analysis_name(tmp_path / "v.mp4", "faceapi"), truth + [false_joy], 11.0,
                says=lambda lab: "neutral" if lab == "anger" else lab, features=False, no_face=[(9.0, 11.0)])
    out_json = tmp_path / "r.json"
    code, out, err = _score(["score", str(m), "--analyses", str(analyses), "--json", str(out_json)], capsys)
    assert code == 0, err
    s = json.loads(out_json.read_text())["per_subject"]["cam"]
    assert s["per_label"]["surprise"] == {"precision": 1.0, "recall": 1.0, "f1": 1.0, "c_ratio": 0.0, "detected": 1, "ground_truth": 1, "matched": 1}
    assert s["per_label"]["joy"] == {"precision": 0.5, "recall": 1.0, "f1": pytest.approx(2 / 3), "c_ratio": 1.0, "detected": 2, "ground_truth": 1, "matched": 1}
    assert s["per_label"]["anger"] == {"precision": None, "recall": 0.0, "f1": 0.0, "c_ratio": 0.0, "detected": 0, "ground_truth": 1, "matched": 0}
    assert s["pooled"]["detected"] == 3 and s["pooled"]["matched"] == 2 and s["pooled"]["ground_truth"] == 3
    assert set(s["per_label"]) == set(CANONICAL_LABELS) - {"neutral"}
    frames = s["predictions"]["videos"][0]["frames"]["label"]
    assert frames[-1] is None and frames[int(1.5 * FPS)] == "joy"
    assert "C-Ratio" in out and "Subject cam (canonical recogniser: face-api, HMM-smoothed); 1 video(s), 0 image(s)" in out


def test_missing_or_foreign_probabilities_are_named(tmp_path, analyses, capsys) -> None:
    m = manifest(tmp_path, ["v.mp4,joy,test,cam,1,2"])
    path = analyses / analysis_name(tmp_path / "v.mp4", "faceapi")
    write_video(path, [("joy", 1, 2)], 3.0, network=None)
    code, _, err = _score(["score", str(m), "--analyses", str(analyses)], capsys)
    assert code == 3 and "has no canonical probabilities" in err and "face-api" in err
    write_video(path, [("joy", 1, 2)], 3.0, network="fer")
    code, _, err = _score(["score", str(m), "--analyses", str(analyses)], capsys)
    assert code == 3 and "come from 'fer', not face-api" in err
    path.unlink()
    code, _, err = _score(["score", str(m), "--analyses", str(analyses)], capsys)
    assert code == 3 and "is missing: run the eval command" in err


def test_compare_canonical_prints_a_row_per_network(tmp_path, analyses, capsys) -> None:
    m = manifest(tmp_path, ["a.png,joy,test,cam,,", "b.png,anger,test,cam,,"])
    for net, key, (pa, pb) in (("face-expression", "faceapi", ("joy", "joy")), ("fer", "fer", ("joy", "anger"))):
        write_still(analyses / analysis_name(tmp_path / "a.png", key), pa, network=net)
        write_still(analyses / analysis_name(tmp_path / "b.png", key), pb, network=net, seed=1)
    out_json = tmp_path / "r.json"
    code, out, err = _score(["score", str(m), "--analyses", str(analyses), "--compare-canonical", "--json", str(out_json)], capsys)
    assert code == 0, err
    rows = {line.split()[0]: line.split() for line in out.splitlines() if line.split()[:1] in (["face-api"], ["fer"])}
    assert rows["face-api"][1:3] == ["0.50", "1/2"] and rows["fer"][1:3] == ["1.00", "2/2"]
    doc = json.loads(out_json.read_text())
    assert [n["name"] for n in doc["networks"]] == ["face-api", "fer"]


# ---------------------------------------------------------------- networks and the plan


def test_unknown_networks_and_paths_that_are_not_models(tmp_path, capsys) -> None:
    with pytest.raises(NetworkError, match="unknown canonical network 'resnet'.*faceapi.*fer"):
        resolve_network("resnet")
    assert resolve_network("face-api").key == "faceapi" and resolve_network("FER").key == "fer"
    with pytest.raises(NetworkError, match="no such file"):
        resolve_network(str(tmp_path / "missing.onnx"))
    notes = tmp_path / "notes.txt"
    notes.write_text("hello")
    with pytest.raises(NetworkError, match="not an .onnx model"):
        resolve_network(str(notes))
    model = tmp_path / "mine.onnx"
    model.write_bytes(b"not really a network")
    with pytest.raises(NetworkError, match="no sidecar mine.onnx.json"):
        resolve_network(str(model))
    sidecar = {
        "format": "mimic.canonical-model", "version": 1, "id": "mine", "name": "My CNN", "file": "mine.onnx",
        "sha256": hashlib.sha256(b"something else").hexdigest(), "labels": list(CANONICAL_LABELS),
        "input": {"name": "input", "shape": ["batch", 1, 100, 100], "layout": "NCHW", "range": "grey / 255", "crop": "aligned"},
        "output": "probabilities",
    }
    side = tmp_path / "mine.onnx.json"
    side.write_text("{")
    with pytest.raises(NetworkError, match="not readable JSON"):
        resolve_network(str(model))
    side.write_text(json.dumps({**sidecar, "version": 2}))
    with pytest.raises(NetworkError, match="sidecar mine.onnx.json is invalid"):
        resolve_network(str(model))
    side.write_text(json.dumps(sidecar))
    with pytest.raises(NetworkError, match="sha256 differs"):
        resolve_network(str(model))
    side.write_text(json.dumps({**sidecar, "sha256": hashlib.sha256(model.read_bytes()).hexdigest(), "labels": ["neutral", "happy"]}))
    with pytest.raises(NetworkError, match="lack anger, disgust, fear, sadness, surprise"):
        resolve_network(str(model))
    side.write_text(json.dumps({**sidecar, "sha256": hashlib.sha256(model.read_bytes()).hexdigest()}))
    net = resolve_network(str(model))
    assert net.key.startswith("user-") and net.name == "My CNN" and net.browser_id == "mine"
    assert net.listing["url"] == "/__batch/canonical-model.onnx" and net.listing["input"]["crop"] == "aligned"
    # The command line says the same and exits 3.
    m = manifest(tmp_path, ["a.png,joy,test,cam,,"])
    code, _, err = _score(["plan", str(m), "--canonical", "resnet"], capsys)
    assert code == 3 and "unknown canonical network" in err
    code, out, err = _score(["plan", str(m), "--canonical", str(model), "--compare-canonical"], capsys)
    assert code == 0, err
    plan = json.loads(out)
    assert [p["canonical"] if isinstance(p["canonical"], str) else "user" for p in plan] == ["face-expression", "fer", "user"]
    assert plan[2]["canonical"]["onnx"] == str(model.resolve()) and plan[2]["analysis"].endswith(f".{net.key}.jsonl")


def test_the_plan_asks_for_what_each_subject_needs(tmp_path, capsys) -> None:
    rows = [
        "cam.png,joy,test,cam,,",  # canonical: the network's probabilities
        "cal.mp4,neutral,train,me,0,1", "cal.mp4,joy,train,me,1,2", "t.mp4,joy,test,me,1,2",  # blended: both
        "c.mp4,neutral,train,you,0,1", "c.mp4,wink,train,you,1,2",  # custom: features only
    ]
    m = manifest(tmp_path, rows)
    code, out, err = _score(["plan", str(m)], capsys)
    assert code == 0, err
    plan = {p["path"].rsplit("/", 1)[1]: p for p in json.loads(out)}
    assert {k: (p["canonical"], p["features"], p["cnn"]) for k, p in plan.items()} == {
        "cam.png": ("face-expression", "geometry", False),
        "cal.mp4": ("face-expression", "geometry", False),
        "t.mp4": ("face-expression", "geometry", False),
        "c.mp4": (None, "geometry", False),
    }
    code, out, _ = _score(["plan", str(m), "--blocks", "eq5+hog"], capsys)
    # HoG/LBP only where a set reads them; the canonical subject's still keeps the cheap geometry.
    assert {p["path"].rsplit("/", 1)[1]: p["features"] for p in json.loads(out)} == {
        "cam.png": "geometry", "cal.mp4": "all", "t.mp4": "all", "c.mp4": "all"}
    # The cnn block is face-api's: a blended subject cannot have it with fer's network.
    code, _, err = _score(["plan", str(m), "--blocks", "eq5+cnn", "--canonical", "fer"], capsys)
    assert code == 3 and "cnn block is face-api's embedding" in err


# ---------------------------------------------------------------- blended subjects


CAL = [("joy", 0.0, 1.5), ("surprise", 2.0, 3.5), ("neutral", 4.0, 5.5)]
TEST = [("joy", 1.0, 2.5), ("surprise", 3.5, 5.0), ("joy", 6.0, 7.5), ("surprise", 8.5, 10.0)]


def _blended(tmp_path, analyses, *, ambiguous, network_right):
    rows = [f"cal.mp4,{lab},train,me,{s},{e}" for lab, s, e in CAL] + [f"t.mp4,{lab},test,me,{s},{e}" for lab, s, e in TEST]
    rows += ["s1.png,surprise,test,me,,"]
    m = manifest(tmp_path, rows)
    says = None if network_right else (lambda lab: "joy")
    write_video(analyses / analysis_name(tmp_path / "cal.mp4", "faceapi"), CAL, 6.0, ambiguous=ambiguous, says=says, sharp=8.0, seed=1)
    write_video(analyses / analysis_name(tmp_path / "t.mp4", "faceapi"), TEST, 11.0, ambiguous=ambiguous, says=says, sharp=8.0, seed=2)
    write_still(analyses / analysis_name(tmp_path / "s1.png", "faceapi"), "surprise" if network_right else "joy", seed=3)
    return m


def test_blended_weight_is_fitted_towards_the_expert_that_knows(tmp_path, analyses, capsys) -> None:
    # The set cannot tell joy from surprise (same features); the network can: the fit leans on it.
    m = _blended(tmp_path, analyses, ambiguous=True, network_right=True)
    out_json = tmp_path / "r.json"
    code, out, err = _score(["score", str(m), "--analyses", str(analyses), "--blocks", "eq5", "--json", str(out_json)], capsys)
    assert code == 0, err
    s = json.loads(out_json.read_text())["per_subject"]["me"]
    assert s["recogniser"] == "blended" and s["network"] == "face-api"
    blend = s["blend"]
    assert blend["fitted"] is True and [p["weight"] for p in blend["curve"]] == list(BLEND_GRID)
    at = {p["weight"]: p for p in blend["curve"]}
    assert at[0.0]["f1"] < at[blend["weight"]]["f1"] and blend["weight"] > 0.0
    assert "IoU ≥ 0.5" in blend["objective"]
    assert s["pooled"]["matched"] == 4 and s["accuracy"] == 1.0  # every test performance found, the still right
    assert "blended: personal set joy, neutral, surprise × face-api, W = " in out
    assert "fitted by cross-validation on the train rows" in out and "the same test rows at the app's W = 0.35" in out


def test_blended_weight_leaves_a_network_that_is_wrong(tmp_path, analyses, capsys) -> None:
    # The network calls everything joy; the set's features separate the three cleanly.
    m = _blended(tmp_path, analyses, ambiguous=False, network_right=False)
    out_json = tmp_path / "r.json"
    code, _, err = _score(["score", str(m), "--analyses", str(analyses), "--blocks", "eq5", "--json", str(out_json)], capsys)
    assert code == 0, err
    blend = json.loads(out_json.read_text())["per_subject"]["me"]["blend"]
    at = {p["weight"]: p for p in blend["curve"]}
    assert blend["weight"] < 0.5 and at[1.0]["f1"] < at[blend["weight"]]["f1"]


def test_a_given_blend_weight_is_used_and_checked(tmp_path, analyses, capsys) -> None:
    m = _blended(tmp_path, analyses, ambiguous=True, network_right=True)
    out_json = tmp_path / "r.json"
    code, out, err = _score(["score", str(m), "--analyses", str(analyses), "--blocks", "eq5", "--blend", "0", "--json", str(out_json)], capsys)
    assert code == 0, err
    s = json.loads(out_json.read_text())["per_subject"]["me"]
    assert s["blend"] == {"weight": 0.0, "fitted": False}
    assert "W = 0.00 (given with --blend)" in out
    # The set alone cannot tell the two apart: it finds fewer performances than the fitted blend.
    assert s["pooled"]["matched"] < 4
    code, _, err = _score(["score", str(m), "--analyses", str(analyses), "--blocks", "eq5", "--blend", "1.2"], capsys)
    assert code == 3 and "--blend must be a weight in [0, 1]" in err
