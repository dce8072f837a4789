"""The eval command's back end on synthetic analyses: training per subject, decoding, the report."""

import json

import numpy as np
import pytest

from recognition.evaluation.report import report_to_json
from recognition.evaluation.run import analysis_name, main, score
from training.fixtures import eval_manifest

LABELS = {"neutral": 0.0, "smile": 3.0, "jaw_open": -3.0}


def _analysis(path, segments, fps=30, seed=0, cnn=False):
    """A fake analysis: eq5 features clustered by label over [(label, start_s, end_s)]; with
    ``cnn``, a 256-value cnn block of pure noise (carries nothing about the label)."""
    rng = np.random.default_rng(seed)
    end = max(e for _, _, e in segments)
    lines = []
    for i in range(int(end * fps)):
        t = i / fps
        label = next((lab for lab, s, e in segments if s <= t < e), "neutral")
        x = np.full(10, LABELS[label]) + rng.normal(0, 0.3, 10)
        x[1] = LABELS[label] * -0.5 + rng.normal(0, 0.3)
        features = {"eq5": x.round(6).tolist()}
        if cnn:
            features["cnn"] = rng.normal(0, 1, 256).round(4).tolist()
        lines.append(json.dumps({"frame": i, "timestampMs": t * 1000, "features": features}))
    path.write_text("\n".join(lines) + "\n")


@pytest.fixture()
def workspace(tmp_path):
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"not decoded here: the analysis stands in for it")
    segments = [("smile", 2, 3.5), ("jaw_open", 5, 6.5), ("smile", 8, 9.5), ("jaw_open", 11, 12.5), ("smile", 14, 15.5)]
    analyses = tmp_path / "analyses"
    analyses.mkdir()
    _analysis(analyses / analysis_name(clip), segments + [("neutral", 16, 18)])
    gt = [{"label": lab, "start_s": str(s), "end_s": str(e)} for lab, s, e in segments]
    return tmp_path, clip, analyses, gt


def manifest_rows(gt, clip, subject):
    """One clip as training and test material: each label's first interval trains, the others are scored."""
    first = {}
    for g in gt:
        first.setdefault(g["label"], g)
    later = [g for g in gt if first[g["label"]] is not g]
    return eval_manifest.train_rows(gt, clip, subject) + eval_manifest.scoring_rows(later, clip, subject)


def _write_manifest(path, rows):
    path.write_text("path,label,role,subject,start_s,end_s\n" + "\n".join(",".join(map(str, r)) for r in rows) + "\n")


def test_trains_from_train_rows_and_scores_the_rest(workspace):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    report = score(manifest, analyses, ("eq5",))
    data = json.loads(json.dumps(report_to_json(report)))
    assert set(data) >= {"overall", "per_subject"}
    macro = data["per_subject"]["s1"]["macro"]
    assert macro["f1"] == pytest.approx(1.0)
    assert macro["c_ratio"] == pytest.approx(0.0)


def test_cli_writes_json_and_names_problems(workspace, tmp_path, capsys):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    out = tmp / "report.json"
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "eq5", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["overall"]["subjects"] == 1
    # Blocks the analysis does not have.
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "hog"]) == 3
    assert "lacks feature blocks" in capsys.readouterr().err
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "nose"]) == 3


def test_a_subject_without_train_rows_is_scored_by_the_canonical_recogniser(workspace, capsys):
    # The analysis here carries features only: the canonical network's probabilities are asked for by name.
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, [("clip.mp4", "smile", "test", "s2", 2, 3.5)])
    (analyses / analysis_name(clip, "faceapi")).symlink_to(analyses / analysis_name(clip))
    assert main(["score", str(manifest), "--analyses", str(analyses)]) == 3
    assert "no canonical probabilities" in capsys.readouterr().err


def test_neutral_training_material_is_required(workspace, capsys):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    rows = [r for r in manifest_rows(gt, clip="clip.mp4", subject="s1") if r[1] != "neutral"]
    _write_manifest(manifest, rows)
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "eq5"]) == 3
    assert "neutral" in capsys.readouterr().err


def test_plan_lists_each_media_file_once(workspace, capsys):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    assert main(["plan", str(manifest)]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert [p["analysis"] for p in plan] == [analysis_name(clip)]


def test_feature_sets_are_compared_on_the_same_analyses(tmp_path, capsys):
    clip = tmp_path / "clip.mp4"
    clip.write_bytes(b"stand-in")
    segments = [("smile", 2, 3.5), ("jaw_open", 5, 6.5), ("smile", 8, 9.5), ("jaw_open", 11, 12.5), ("smile", 14, 15.5)]
    analyses = tmp_path / "analyses"
    analyses.mkdir()
    # The cnn block is face-api's embedding: its analysis ran face-api's network.
    _analysis(analyses / analysis_name(clip, "faceapi"), segments + [("neutral", 16, 18)], cnn=True)
    manifest = tmp_path / "m.csv"
    gt = [{"label": lab, "start_s": str(s), "end_s": str(e)} for lab, s, e in segments]
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    out = tmp_path / "cmp.json"
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "eq5,cnn,eq5+cnn", "--json", str(out)]) == 0
    table = capsys.readouterr().out
    rows = {line.split()[0]: line.split() for line in table.splitlines() if line.split() and line.split()[0] in ("eq5", "cnn", "eq5+cnn")}
    assert set(rows) == {"eq5", "cnn", "eq5+cnn"}
    assert rows["eq5"][1] == "10" and rows["cnn"][1] == "256" and rows["eq5+cnn"][1] == "266"
    doc = json.loads(out.read_text())
    f1 = {fs["name"]: fs["report"]["overall"]["macro"]["f1"] for fs in doc["featureSets"]}
    # Noise alone recognises nothing like the geometry does; the geometry carries the combination.
    assert f1["eq5"] == pytest.approx(1.0) and f1["eq5+cnn"] >= 0.8 and (f1["cnn"] or 0.0) < f1["eq5"]


def test_cnn_block_missing_from_the_analysis_says_how_to_analyse(workspace, capsys):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    # The analysis a set with the cnn block reads is face-api's; this one was made without the block.
    (analyses / analysis_name(clip, "faceapi")).symlink_to(analyses / analysis_name(clip))
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "eq5+cnn"]) == 3
    assert "lacks feature blocks ['cnn']: analyse with --features all --cnn" in capsys.readouterr().err
    assert main(["score", str(manifest), "--analyses", str(analyses), "--blocks", "eq5,,nose"]) == 3
    assert "feature sets handcrafted, cnn, handcrafted+cnn" in capsys.readouterr().err
