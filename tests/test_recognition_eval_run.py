"""The eval command's back end on synthetic analyses: training per subject, decoding, the report."""

import json

import numpy as np
import pytest

from recognition.evaluation.report import report_to_json
from recognition.evaluation.run import analysis_name, main, score
from training.fixtures.eval_manifest import manifest_rows

LABELS = {"neutral": 0.0, "smile": 3.0, "jaw_open": -3.0}


def _analysis(path, segments, fps=30, seed=0):
    """A fake analysis: eq5 features clustered by label over [(label, start_s, end_s)]."""
    rng = np.random.default_rng(seed)
    end = max(e for _, _, e in segments)
    lines = []
    for i in range(int(end * fps)):
        t = i / fps
        label = next((lab for lab, s, e in segments if s <= t < e), "neutral")
        x = np.full(10, LABELS[label]) + rng.normal(0, 0.3, 10)
        x[1] = LABELS[label] * -0.5 + rng.normal(0, 0.3)
        lines.append(json.dumps({"frame": i, "timestampMs": t * 1000, "features": {"eq5": x.round(6).tolist()}}))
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


def test_a_subject_without_train_rows_needs_the_canonical_recogniser(workspace, capsys):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, [("clip.mp4", "smile", "test", "s2", 2, 3.5)])
    assert main(["score", str(manifest), "--analyses", str(analyses)]) == 3
    assert "canonical recogniser" in capsys.readouterr().err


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
