"""Writes tests/vectors/classify.v1.json: the shared reference for the Python and TypeScript
classify + smooth code (web/src/classify/parity.test.ts).

Run ``python -m recognition.vectors_classify`` from the repo root (``--check`` only compares). The
output is a pure function of this file: seeded training, every float rounded to 9 significant
digits *before* it is used (model, frames) and when written (expectations), fixed key order and
separators — so CI can regenerate it and ``git diff --exit-code``.

Layout: {format, version, generator, tolerance: {abs, rel}, models: {name: model JSON}, cases: [
  {name, description, model: <name>, frames: [[d numbers | null]], steps: [
     {scores: [L], weights: {label: [tN]}, posterior: [L], label} | {error: <substring>}]}]}.
JSON has no NaN, so ``null`` in a frame stands for NaN. A step with ``error`` must be rejected
with a message containing that text and must leave the state unchanged (the next step continues
from the state before it). Match: |actual − expected| ≤ abs + rel·|expected|.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from .classify.ensemble import initial_ensemble_state, score_ensembles
from .classify.hmm import initial_hmm_state, transition_matrix
from .classify.model import ExpressionModel, InputTransform, model_from_json, model_to_json
from .classify.recognizer import RecognizerState, recognize_step
from .classify.svm import SvmConfig
from .classify.synthetic import cluster_centres, demonstrations, performance
from .classify.train import TrainConfig, train_expression_model

FORMAT = "mimic.classify-vectors"
VERSION = 1
GENERATOR = "python -m recognition.vectors_classify"
OUTPUT = Path(__file__).resolve().parent.parent / "tests" / "vectors" / "classify.v1.json"
# 9 significant digits written; arithmetic-order differences between numpy and JS stay far below.
TOLERANCE = {"abs": 1e-8, "rel": 1e-6}
# Decisions (signs, arg-max, thresholds) in trained cases must clear this gap, so float noise in
# another implementation cannot flip them; the hand-made "ties" case is exact instead.
DECISION_GAP = 1e-6


def r9(v: float) -> float:
    """Round to 9 significant digits (the file's precision)."""
    return float(f"{v:.9g}")


def _round_tree(node: Any) -> Any:
    if isinstance(node, float):
        return r9(node)
    if isinstance(node, list):
        return [_round_tree(v) for v in node]
    if isinstance(node, dict):
        return {k: _round_tree(v) for k, v in node.items()}
    return node


def _rounded_model(model: ExpressionModel) -> tuple[dict[str, Any], ExpressionModel]:
    data = _round_tree(model_to_json(model))
    return data, model_from_json(data)


def _check_margins(model: ExpressionModel, state: RecognizerState, x: np.ndarray, case: str) -> None:
    scores, margins = score_ensembles(model, state.ensemble, x)
    near = min(np.min(np.abs(margins)), np.min(np.abs(scores)))
    if near < DECISION_GAP:
        raise AssertionError(f"{case}: a margin or score is within {DECISION_GAP} of 0; pick another seed")


def _check_decision(model: ExpressionModel, posterior: np.ndarray, case: str) -> None:
    order = np.argsort(-posterior, kind="stable")
    top = int(order[0])
    if posterior[top] - posterior[order[1]] < DECISION_GAP:
        raise AssertionError(f"{case}: near-tie in the posterior; pick another seed")
    if top != 0 and abs(posterior[top] - model.hmm.thresholds[top]) < DECISION_GAP:
        raise AssertionError(f"{case}: posterior within {DECISION_GAP} of its threshold")


def run_case(model: ExpressionModel, frames: list[list[float | None]], case: str, exact: bool = False) -> list[dict[str, Any]]:
    """Expected per-step outputs of ``recognize_step`` from a fresh session (what the file stores)."""
    state = RecognizerState(initial_ensemble_state(model), initial_hmm_state(model.n_labels))
    a = transition_matrix(model.hmm.params, model.n_labels)
    steps: list[dict[str, Any]] = []
    for frame in frames:
        x = np.array([math.nan if v is None else v for v in frame], dtype=np.float64)
        try:
            if not exact and np.all(np.isfinite(x)):
                _check_margins(model, state, x, case)
            state, out = recognize_step(model, state, x, a)
        except ValueError as err:
            msg = str(err)
            steps.append({"error": "non-finite" if "non-finite" in msg else msg})
            continue
        if not exact:
            _check_decision(model, out.posterior, case)
        weights = {
            lab: [r9(float(v)) for v in state.ensemble.weights[model.svm_start[i] : model.svm_start[i + 1]]]
            for i, lab in enumerate(model.labels)
        }
        steps.append(
            {
                "scores": [r9(float(v)) for v in out.scores],
                "weights": weights,
                "posterior": [r9(float(v)) for v in out.posterior],
                "label": out.label,
            }
        )
    return steps


def _frames(x: np.ndarray) -> list[list[float | None]]:
    return [[r9(float(v)) for v in row] for row in x]


def _tie_model() -> dict[str, Any]:
    """Hand-made: 'a' and 'b' have identical SVMs (exact score and posterior ties), and a's second
    SVM has margin exactly 0 on some frames (0 counts as a negative decision)."""
    same = {"svms": [{"w": [1.0, 0.0], "b": 0.0}, {"w": [0.0, 1.0], "b": 0.0}], "weights": [0.5, 0.5]}
    return {
        "format": "mimic.expression-model",
        "version": 1,
        "labels": ["neutral", "a", "b"],
        "featureSchema": "vectors-ties",
        "featureCount": 2,
        "standardisation": {"mean": [0.0, 0.0], "std": [1.0, 1.0]},
        "ensembles": {
            "neutral": {"svms": [{"w": [-1.0, 0.0], "b": -0.5}, {"w": [0.0, -1.0], "b": -0.5}], "weights": [0.5, 0.5]},
            "a": same,
            "b": json.loads(json.dumps(same)),
        },
        "hmm": {
            "params": {"neutralStay": 0.5, "neutralLeave": 0.25, "expressionStay": 1.0, "expressionSwitch": 0.0},
            "thresholds": {"a": 0.3, "b": 0.3},
            "temperature": 0.5,
        },
        "beta": 0.25,
        "trainedWith": {"handMade": True},
    }


def _transform_model(cfg: TrainConfig) -> tuple[dict[str, Any], ExpressionModel, np.ndarray]:
    """Neutral + 2 expressions on 30-d frames of which 12 are selected, then PCA to 5 values: the
    selection + projection path of inference (the training code fits the selection from hog / lbp
    regions; here the selected indices are fixed, so the model stays small)."""
    labels = ("neutral", "jaw_open", "smile")
    c = cluster_centres(3, 30, seed=31, separation=1.6)
    recs = demonstrations(c, labels, frames=20, noise=0.7, seed=32)
    selected = np.array([0, 2, 3, 5, 8, 11, 13, 17, 19, 23, 26, 29])
    sub = [replace(r, features=r.features[:, selected]) for r in recs]
    pca = replace(cfg, pca_min_features_plain=8, pca_components=5, pca_variance=1.0)
    m = train_expression_model(sub, feature_schema="vectors-synthetic-30-select-12-pca-5", config=pca)
    t = m.transform
    assert t is not None and t.components is not None and t.components.shape == (5, 12)
    full = replace(m, transform=InputTransform(30, selected, t.projection_mean, t.components))
    data, model = _rounded_model(full)
    x, _ = performance(c, [(0, 4), (1, 6), (0, 3), (2, 6), (0, 3)], noise=0.7, seed=33)
    return data, model, x


def build_vectors() -> dict[str, Any]:
    """The whole vectors document (deterministic)."""
    cfg = TrainConfig(seed=7, repeats=2, svm=SvmConfig(iterations=150), cv_folds=2, sweeps=2, threshold=0.5)
    # Main model: neutral + 3 expressions, 8-d features, 20 frames each.
    labels4 = ("neutral", "brows_up", "mouth_left", "tongue_out")
    c4 = cluster_centres(4, 8, seed=11, separation=1.6)
    recs4 = demonstrations(c4, labels4, frames=20, noise=0.7, seed=12)
    json4, model4 = _rounded_model(train_expression_model(recs4, feature_schema="vectors-synthetic-8", config=cfg))
    x4, _ = performance(c4, [(0, 6), (2, 1), (0, 5), (1, 8), (0, 4), (3, 7), (0, 3), (2, 6)], noise=0.7, seed=13)
    # Single expression + neutral.
    labels2 = ("neutral", "smile")
    c2 = cluster_centres(2, 8, seed=21, separation=1.6)
    recs2 = demonstrations(c2, labels2, frames=20, noise=0.7, seed=22)
    json2, model2 = _rounded_model(train_expression_model(recs2, feature_schema="vectors-synthetic-8", config=cfg))
    x2, _ = performance(c2, [(0, 4), (1, 8), (0, 4)], noise=0.7, seed=23)
    tie_json = _tie_model()
    tie_model = model_from_json(tie_json)
    json_t, model_t, x_t = _transform_model(cfg)
    seq_t = _frames(x_t)
    seq_t[5] = list(seq_t[5])
    seq_t[5][1] = None  # index 1 is not selected: the frame is still rejected

    seq4 = _frames(x4)
    nan_frames: list[list[float | None]] = [seq4[12], list(seq4[13]), seq4[14]]
    nan_frames[1][2] = None
    cases = [
        {
            "name": "clustered-sequence",
            "description": "neutral + 3 expressions; a 1-frame mouth_left spike at frame 6, then sustained segments",
            "model": "clustered4",
            "frames": seq4,
        },
        {
            "name": "all-zero-features",
            "description": "all-zero feature vectors (raw zeros; standardised they are -mean/std)",
            "model": "clustered4",
            "frames": [[0.0] * 8] * 3,
        },
        {
            "name": "nan-feature",
            "description": "frame 1 has NaN (null) at index 2: rejected, state unchanged, frame 2 continues",
            "model": "clustered4",
            "frames": nan_frames,
        },
        {
            "name": "single-expression",
            "description": "neutral + one expression",
            "model": "single",
            "frames": _frames(x2),
        },
        {
            "name": "ties",
            "description": "identical ensembles tie exactly (arg-max takes the lower index); zero margins decide negative",
            "model": "ties",
            "frames": [[1.0, 0.0], [2.0, 0.0], [0.0, 0.0], [1.0, 1.0], [-1.0, -1.0]],
        },
        {
            "name": "selection-and-projection",
            "description": "inputTransform: 12 of 30 features selected, standardised, projected on 5 "
            "components; frame 5 has NaN at an unselected index and is rejected all the same",
            "model": "transform",
            "frames": seq_t,
        },
    ]
    models = {
        "clustered4": (json4, model4),
        "single": (json2, model2),
        "ties": (tie_json, tie_model),
        "transform": (json_t, model_t),
    }
    for case in cases:
        model = models[case["model"]][1]
        case["steps"] = run_case(model, case["frames"], case["name"], exact=case["name"] == "ties")
    return {
        "format": FORMAT,
        "version": VERSION,
        "generator": GENERATOR,
        "tolerance": TOLERANCE,
        "models": {k: v[0] for k, v in models.items()},
        "cases": cases,
    }


def render(doc: dict[str, Any]) -> str:
    """Serialise with fixed layout: one line per top-level field and per case, for readable diffs."""
    head = {k: doc[k] for k in ("format", "version", "generator", "tolerance")}
    lines = ["{"]
    for k, v in head.items():
        lines.append(f"{json.dumps(k)}:{json.dumps(v, separators=(',', ':'))},")
    lines.append('"models":{')
    names = list(doc["models"])
    for i, name in enumerate(names):
        sep = "," if i < len(names) - 1 else ""
        lines.append(f"{json.dumps(name)}:{json.dumps(doc['models'][name], separators=(',', ':'))}{sep}")
    lines.append("},")
    lines.append('"cases":[')
    for i, case in enumerate(doc["cases"]):
        sep = "," if i < len(doc["cases"]) - 1 else ""
        lines.append(json.dumps(case, separators=(",", ":")) + sep)
    lines.append("]}")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    """Write (or with --check, compare) the vectors file; exit 1 when --check finds a difference."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare with the file instead of writing it")
    ap.add_argument("--output", type=Path, default=OUTPUT)
    args = ap.parse_args(argv)
    text = render(build_vectors())
    if args.check:
        same = args.output.exists() and args.output.read_text() == text
        print(f"{args.output}: {'up to date' if same else 'DIFFERS; run ' + GENERATOR}")
        return 0 if same else 1
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(text)
    print(f"wrote {args.output} ({len(text)} bytes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
