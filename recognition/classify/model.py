"""The trained expression model and its versioned JSON form (read by web/src/classify/model.ts).

The file's shape is ``model_document.ExpressionModelDocument`` (its one description; the JSON
Schema and the TypeScript type are generated from it). Labels[0] is always the neutral state.

With an ``inputTransform`` a frame x (d = featureCount values, all checked finite) goes
x → x[selectedIndices] (d_sel) → z = (· − mean) / std (standardisation has d_sel entries) →
p = components · (z − projection.mean) (k values) → SVM margins w · p + b (w has k entries, or
d_sel without a projection). A model without the field is exactly the original version 1.

``weights`` are the initial ensemble weights (1/(tN) after training); the online decay of eq. 12–13
is runtime state and never written back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .hmm import HmmConfig, TransitionParams, transition_matrix
from .model_document import MODEL_FORMAT, MODEL_VERSION

__all__ = [
    "MODEL_FORMAT",
    "MODEL_VERSION",
    "ModelFormatError",
    "InputTransform",
    "ExpressionModel",
    "model_to_json",
    "model_from_json",
]


class ModelFormatError(ValueError):
    """The JSON is not a valid version-1 expression model; the message names the offending field."""


@dataclass(frozen=True)
class InputTransform:
    """Feature selection and projection fitted at training time (see the module docstring).

    ``selected`` (d_sel,) ascending indices into the raw d-vector, or None for all of them;
    ``projection_mean`` (d_sel,) and ``components`` (k, d_sel), both None without a projection.
    """

    feature_count: int  # d, the raw input length
    selected: np.ndarray | None = None
    projection_mean: np.ndarray | None = None
    components: np.ndarray | None = None

    @property
    def n_selected(self) -> int:
        """d_sel: the length of the standardisation vectors."""
        return self.feature_count if self.selected is None else int(self.selected.shape[0])

    @property
    def n_outputs(self) -> int:
        """What the SVMs act on: k with a projection, else d_sel."""
        return self.n_selected if self.components is None else int(self.components.shape[0])


@dataclass(frozen=True)
class ExpressionModel:
    """Ensembles of all labels stacked into one matrix so a frame is scored with one product.

    Rows ``svm_start[l]:svm_start[l + 1]`` of ``svm_w``/``svm_b``/``initial_weights`` belong to
    label ``l``; ``svm_owner[k]`` is the label of row k.
    """

    labels: tuple[str, ...]
    feature_schema: str | int | float
    mean: np.ndarray  # (d,)
    std: np.ndarray  # (d,), > 0
    svm_w: np.ndarray  # (K, d) on standardised features, or (K, transform.n_outputs)
    svm_b: np.ndarray  # (K,)
    svm_start: np.ndarray  # (L + 1,) int
    initial_weights: np.ndarray  # (K,), each label's block sums to 1
    hmm: HmmConfig
    beta: float
    trained_with: dict[str, Any] = field(default_factory=dict)
    transform: InputTransform | None = None  # selection / projection before the SVMs

    @property
    def n_labels(self) -> int:
        """Number of HMM states (neutral + expressions)."""
        return len(self.labels)

    @property
    def n_features(self) -> int:
        """Raw feature vector length d (what a caller passes per frame)."""
        return int(self.mean.shape[0]) if self.transform is None else self.transform.feature_count

    @cached_property
    def svm_owner(self) -> np.ndarray:
        """(K,) label index of each SVM row (cached: the decay needs it every frame)."""
        return np.repeat(np.arange(self.n_labels), np.diff(self.svm_start))


def _floats(values: np.ndarray) -> list[float]:
    return [float(v) for v in np.asarray(values, dtype=np.float64).ravel()]


def model_to_json(model: ExpressionModel) -> dict[str, Any]:
    """The JSON-ready dict (full float precision; ``json.dumps`` it)."""
    ensembles: dict[str, Any] = {}
    for li, label in enumerate(model.labels):
        lo, hi = int(model.svm_start[li]), int(model.svm_start[li + 1])
        ensembles[label] = {
            "svms": [{"w": _floats(model.svm_w[k]), "b": float(model.svm_b[k])} for k in range(lo, hi)],
            "weights": _floats(model.initial_weights[lo:hi]),
        }
    p = model.hmm.params
    out = {
        "format": MODEL_FORMAT,
        "version": MODEL_VERSION,
        "labels": list(model.labels),
        "featureSchema": model.feature_schema,
        "featureCount": model.n_features,
        "standardisation": {"mean": _floats(model.mean), "std": _floats(model.std)},
        "ensembles": ensembles,
        "hmm": {
            "params": {
                "neutralStay": p.neutral_stay,
                "neutralLeave": p.neutral_leave,
                "expressionStay": p.expression_stay,
                "expressionSwitch": p.expression_switch,
            },
            "thresholds": {label: float(model.hmm.thresholds[i]) for i, label in enumerate(model.labels) if i > 0},
            "temperature": float(model.hmm.temperature),
        },
        "beta": float(model.beta),
        "trainedWith": dict(model.trained_with),
    }
    t = model.transform
    if t is not None:
        tj: dict[str, Any] = {}
        if t.selected is not None:
            tj["selectedIndices"] = [int(i) for i in t.selected]
        if t.components is not None:
            tj["projection"] = {
                "mean": _floats(t.projection_mean),
                "components": [_floats(row) for row in t.components],
            }
        out["inputTransform"] = tj
    return out


def _num(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ModelFormatError(f"{where} must be a finite number, got {value!r}")
    return float(value)


def _vec(value: Any, length: int, where: str) -> np.ndarray:
    if not isinstance(value, list) or len(value) != length:
        got = f"length {len(value)}" if isinstance(value, list) else type(value).__name__
        raise ModelFormatError(f"{where} must be an array of {length} numbers, got {got}")
    return np.array([_num(v, f"{where}[{i}]") for i, v in enumerate(value)], dtype=np.float64)


def _obj(value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ModelFormatError(f"{where} must be an object")
    return value


def _selection(value: Any, d: int) -> np.ndarray | None:
    tj = _obj(value, "inputTransform")
    raw = tj.get("selectedIndices")
    if raw is None:
        return None
    if not isinstance(raw, list) or not raw:
        raise ModelFormatError("inputTransform.selectedIndices must be a non-empty array")
    prev = -1
    for i, v in enumerate(raw):
        if isinstance(v, bool) or not isinstance(v, int) or not prev < v < d:
            raise ModelFormatError(
                f"inputTransform.selectedIndices[{i}] must be an integer in 0..{d - 1}, above the one before"
            )
        prev = v
    return np.array(raw, dtype=np.int64)


def _transform(value: Any, d: int, selected: np.ndarray | None) -> InputTransform:
    """The transform, its selection already read (standardisation is checked in between, so a wrong
    featureCount is reported there first, as for a model without a transform)."""
    tj = _obj(value, "inputTransform")
    d_sel = d if selected is None else len(selected)
    mean = components = None
    if tj.get("projection") is not None:
        pj = _obj(tj["projection"], "inputTransform.projection")
        mean = _vec(pj.get("mean"), d_sel, "inputTransform.projection.mean")
        rows = pj.get("components")
        if not isinstance(rows, list) or not rows:
            raise ModelFormatError("inputTransform.projection.components must be a non-empty array of rows")
        components = np.vstack([_vec(r, d_sel, f"inputTransform.projection.components[{i}]") for i, r in enumerate(rows)])
    return InputTransform(feature_count=d, selected=selected, projection_mean=mean, components=components)


def model_from_json(data: Any) -> ExpressionModel:
    """Validate and load a version-1 model dict; raises ModelFormatError naming the bad field."""
    root = _obj(data, "model")
    if root.get("format") != MODEL_FORMAT:
        raise ModelFormatError(f"format must be {MODEL_FORMAT!r}, got {root.get('format')!r}")
    if root.get("version") != MODEL_VERSION:
        raise ModelFormatError(f"unsupported version {root.get('version')!r} (this reader knows {MODEL_VERSION})")
    labels = root.get("labels")
    if (
        not isinstance(labels, list)
        or len(labels) < 2
        or not all(isinstance(s, str) and s for s in labels)
        or len(set(labels)) != len(labels)
    ):
        raise ModelFormatError("labels must be at least 2 distinct non-empty strings (neutral first)")
    schema = root.get("featureSchema")
    if isinstance(schema, bool) or not isinstance(schema, (str, int, float)):
        raise ModelFormatError("featureSchema must be a string or number")
    d = root.get("featureCount")
    if isinstance(d, bool) or not isinstance(d, int) or d < 1:
        raise ModelFormatError(f"featureCount must be a positive integer, got {d!r}")
    # null counts as absent (a schema-validated document may carry "inputTransform": null)
    has_transform = root.get("inputTransform") is not None
    selected = _selection(root["inputTransform"], d) if has_transform else None
    d_sel = d if selected is None else len(selected)
    st = _obj(root.get("standardisation"), "standardisation")
    mean = _vec(st.get("mean"), d_sel, "standardisation.mean")
    std = _vec(st.get("std"), d_sel, "standardisation.std")
    if np.any(std <= 0):
        raise ModelFormatError("standardisation.std must be > 0")
    transform = _transform(root["inputTransform"], d, selected) if has_transform else None
    d_svm = d if transform is None else transform.n_outputs
    ens = _obj(root.get("ensembles"), "ensembles")
    ws, bs, iw, start = [], [], [], [0]
    for label in labels:
        e = _obj(ens.get(label), f"ensembles[{label!r}]")
        svms = e.get("svms")
        if not isinstance(svms, list) or not svms:
            raise ModelFormatError(f"ensembles[{label!r}].svms must be a non-empty array")
        for k, s in enumerate(svms):
            s = _obj(s, f"ensembles[{label!r}].svms[{k}]")
            ws.append(_vec(s.get("w"), d_svm, f"ensembles[{label!r}].svms[{k}].w"))
            bs.append(_num(s.get("b"), f"ensembles[{label!r}].svms[{k}].b"))
        w = _vec(e.get("weights"), len(svms), f"ensembles[{label!r}].weights")
        if np.any(w < 0) or not np.sum(w) > 0:
            raise ModelFormatError(f"ensembles[{label!r}].weights must be >= 0 with a positive sum")
        iw.append(w / np.sum(w))
        start.append(start[-1] + len(svms))
    hmm = _obj(root.get("hmm"), "hmm")
    pj = _obj(hmm.get("params"), "hmm.params")
    params = TransitionParams(
        *(_num(pj.get(k), f"hmm.params.{k}") for k in ("neutralStay", "neutralLeave", "expressionStay", "expressionSwitch"))
    )
    thj = _obj(hmm.get("thresholds"), "hmm.thresholds")
    thresholds = np.zeros(len(labels))
    for i, label in enumerate(labels[1:], start=1):
        thresholds[i] = _num(thj.get(label), f"hmm.thresholds[{label!r}]")
    temperature = _num(hmm.get("temperature"), "hmm.temperature")
    if temperature <= 0:
        raise ModelFormatError("hmm.temperature must be > 0")
    beta = _num(root.get("beta"), "beta")
    if not 0 <= beta < 1:
        raise ModelFormatError(f"beta must be in [0, 1), got {beta}")
    try:  # same rule as inference, so a loadable model can always run
        transition_matrix(params, len(labels))
    except ValueError as err:
        raise ModelFormatError(f"hmm.params: {err}") from None
    trained_with = root.get("trainedWith", {})
    return ExpressionModel(
        labels=tuple(labels),
        feature_schema=schema,
        mean=mean,
        std=std,
        svm_w=np.vstack(ws),
        svm_b=np.array(bs),
        svm_start=np.array(start, dtype=np.int64),
        initial_weights=np.concatenate(iw),
        hmm=HmmConfig(params, thresholds, temperature),
        beta=beta,
        trained_with=dict(trained_with) if isinstance(trained_with, dict) else {},
        transform=transform,
    )
