"""The tuning command (recognition.evaluation.tune) on the eval tests' synthetic analyses: it must
score exactly as npm run eval scores, and print the coaching confusion the training stores."""

import json
from dataclasses import fields

import pytest

from recognition.classify.train import TrainConfig
from recognition.evaluation import run, tune
from recognition.evaluation.report import report_to_json
from tests.test_recognition_eval_run import _write_manifest, manifest_rows, workspace  # noqa: F401 (a fixture)


def _reader(manifest, analyses, blocks):
    plan = run.plan_analyses(run.parse_manifest(manifest), [blocks], [run.BUILT_IN[run.DEFAULT_NETWORK]])
    return plan, tune._Reader(analyses, plan, blocks)


def test_scores_as_the_eval_command_does_and_keeps_what_training_stored(workspace):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    plan, read = _reader(manifest, analyses, ("eq5",))
    cfg = TrainConfig(seed=3)
    report, trained = tune.score_custom(manifest, read, cfg)
    expected = run.score(manifest, analyses, ("eq5",), cfg, plan=plan)
    assert json.dumps(report_to_json(report)) == json.dumps(report_to_json(expected))
    (t,) = trained
    assert t["subject"] == "s1" and t["labels"] == ["neutral", "jaw_open", "smile"]
    conf = t["cvConfusion"]
    assert len(conf) == 3 and all(len(r) == 3 for r in conf) and sum(map(sum, conf)) > 0
    text = tune.format_confusion(t, "m.csv [eq5]")
    assert "subject s1" in text and "recall" in text
    assert text.splitlines()[2].split()[0] == "neutral" and len(text.splitlines()) == 5


def test_each_variant_flips_its_own_choice_only():
    base = TrainConfig()
    vs = tune.variants(base)
    assert vs[0].name == "defaults" and vs[0].config == base
    names = [v.name for v in vs]
    assert len(set(names)) == len(names)
    for v in vs[1:]:
        changed = {f.name for f in fields(TrainConfig) if getattr(v.config, f.name) != getattr(base, f.name)}
        assert changed and changed <= {"pca_min_features", "pca_min_features_plain", "pca_block_balance", "pca_scale",
                                       "select_regions"}, (v.name, changed)


def test_the_table_has_a_row_per_variant_and_a_cell_per_manifest_and_set(workspace, tmp_path):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    _, read = _reader(manifest, analyses, ("eq5",))
    chosen = tune.variants()[:2]
    table = {}
    for v in chosen:
        report, trained = tune.score_custom(manifest, read, v.config)
        table[(v.name, 0, "eq5")] = {"testF1": report.overall.macro.f1, "cvF1": trained[0]["cvScore"]}
    lines = tune.format_table([manifest], [("eq5", ("eq5",))], chosen, table).splitlines()
    assert len(lines) == 2 + len(chosen) and lines[1].split()[-1] == f"{manifest.parent.name}:eq5"
    assert lines[2].startswith("defaults") and lines[2].split()[-3:] == [f"{table[('defaults', 0, 'eq5')]['testF1']:.2f}", "/",
                                                                         f"{table[('defaults', 0, 'eq5')]['cvF1']:.2f}"]


def test_unknown_variants_are_named(capsys, tmp_path):
    assert tune.main([str(tmp_path / "m.csv"), "--only", "defaults,no such variant"]) == 3
    err = capsys.readouterr().err
    assert "unknown ['no such variant']" in err and "pca_scale unit" in err


def test_the_command_prints_the_table_from_an_analyses_folder(workspace, capsys):
    tmp, clip, analyses, gt = workspace
    manifest = tmp / "m.csv"
    _write_manifest(manifest, manifest_rows(gt, clip="clip.mp4", subject="s1"))
    out = tmp / "tune.json"
    assert tune.main([str(manifest), "--analyses", str(analyses), "--blocks", "eq5", "--only", "defaults,pca_scale unit",
                      "--json", str(out)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].split()[-1] == f"{tmp.name}:eq5" and lines[2].startswith("defaults") and lines[3].startswith("pca_scale unit")
    rows = json.loads(out.read_text())["rows"]
    assert [r["variant"] for r in rows] == ["defaults", "pca_scale unit"] and rows[0]["testF1"] == pytest.approx(1.0)
