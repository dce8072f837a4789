"""The canonical and the blended recognisers as the eval runs them, and the blend weight's fit.

- Canonical (a subject with no train rows): the network's probabilities of every frame through
  ``CANONICAL_HMM`` (recognition.canonical.smoothing), as the canonical worker smooths them. A still
  image is one frame, decided without smoothing: the arg-max if it clears 0.5, else neutral.
- Blended (train rows labelled only with canonical expressions, as "Teach Mimic your face" records
  them): the personal set's smoothed posterior × the network's smoothed posterior, the product of
  experts of the app's expression decision (recognition.classify.decision, at the blend's default
  threshold 0.5). A frame whose face has no network answer falls back to the set's own label, as the app
  does. A still: the set's unsmoothed posterior (softmax of its ensembles) × the raw probabilities.
- The weight W: by cross-validation on the train rows (``fit_blend_weight``): the personal set's
  held-out scores (recognition.classify.train.cross_validated_scores), smoothed by the trained
  model's HMM, are blended with the same frames' smoothed canonical posteriors at every W of a
  grid over [0, 1]; the objective is the pooled interval F1 at IoU ≥ 0.5 over the held-out
  sequences (the measure the eval reports), ties broken by frame accuracy, then by nearness to
  the app's 0.35.

One difference from the app stays: batch mode runs the network on every frame, the app on every
fourth at most (the HMM carrying the frames between).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from recognition.canonical.blend import CANONICAL_PRIOR_WEIGHT
from recognition.classify.decision import DecisionSettings, DecisionState, Expression, RecogniserAnswer, decide_expression
from recognition.canonical.labels import CANONICAL_LABELS
from recognition.canonical.smoothing import decide_canonical_frame, initial_canonical_smoother, smooth_canonical
from recognition.classify.ensemble import initial_ensemble_state, score_ensembles
from recognition.classify.hmm import decode_label, emission_probabilities, hmm_step, initial_hmm_state, transition_matrix
from recognition.classify.model import ExpressionModel
from recognition.classify.recognizer import initial_recognizer_state, recognize_step
from recognition.classify.train import LabelledRecording, TrainConfig, cross_validated_scores, feature_layout

from .intervals import frame_intervals
from .metrics import DEFAULT_MIN_IOU, IntervalCounts, match_intervals

__all__ = [
    "BLEND_GRID",
    "BLEND_OBJECTIVE",
    "BlendPoint",
    "BlendFit",
    "blended_image_expression",
    "blended_video_expressions",
    "canonical_video_expressions",
    "decode_canonical_video",
    "decide_canonical_image",
    "decode_blended_video",
    "decide_blended_image",
    "fit_blend_weight",
]

#: The weights the fit tries: 0 (the personal set alone) to 1 (the network alone) in steps of 0.05.
BLEND_GRID: tuple[float, ...] = tuple(round(0.05 * i, 2) for i in range(21))
BLEND_OBJECTIVE = ("pooled interval F1 at IoU ≥ 0.5 over the held-out frames; ties: frame accuracy, "
                   f"then nearest the app's {CANONICAL_PRIOR_WEIGHT:g}")
# The held-out sequences have no timestamps of their own; frames stand 1/30 s apart, as recorded.
_CV_FPS = 30.0

Probabilities = np.ndarray | None


def canonical_video_expressions(probabilities: Sequence[Probabilities]) -> list[Expression | None]:
    """The app's expression of every frame without a set: the network's smoothed posterior through
    the expression decision; a frame without a face (None) decides nothing and keeps the state."""
    s = initial_canonical_smoother()
    decision = DecisionState()
    out: list[Expression | None] = []
    for p in probabilities:
        if p is None:
            out.append(None)
            continue
        s, posterior, label = smooth_canonical(s, p)
        decision, e = decide_expression(decision, True, None, RecogniserAnswer.of(CANONICAL_LABELS, posterior, label))
        out.append(e)
    return out


def decode_canonical_video(probabilities: Sequence[Probabilities]) -> list[str | None]:
    """Smoothed labels frame by frame, through the expression decision as the app runs it without a
    set; a frame without a face (None) decides nothing and keeps the state."""
    return [None if e is None else e.label for e in canonical_video_expressions(probabilities)]


def decide_canonical_image(p: Probabilities) -> str | None:
    """A still: the network's own answer, thresholded; None without a face."""
    return None if p is None else decide_canonical_frame(p)


def blended_video_expressions(
    model: ExpressionModel, features: Sequence[np.ndarray | None], probabilities: Sequence[Probabilities], weight: float
) -> list[Expression | None]:
    """The app's per-frame expression with a blended set: both recognisers step on every frame with a
    face; the expression is their blend (or the set's alone on a frame the network did not answer)."""
    if len(features) != len(probabilities):
        raise ValueError(f"{len(features)} feature frames but {len(probabilities)} probability frames")
    rs = initial_recognizer_state(model)
    cs = initial_canonical_smoother()
    decision = DecisionState()
    settings = DecisionSettings(blend_canonical=True, canonical_weight=weight)
    a = transition_matrix(model.hmm.params, model.n_labels)
    out: list[Expression | None] = []
    for x, p in zip(features, probabilities):
        if x is None:
            out.append(None)
            continue
        rs, r = recognize_step(model, rs, x, a)
        network = None
        if p is not None:
            cs, posterior, label = smooth_canonical(cs, p)
            network = RecogniserAnswer.of(CANONICAL_LABELS, posterior, label)
        decision, e = decide_expression(decision, True, RecogniserAnswer.of(model.labels, r.posterior, r.label), network, settings)
        out.append(e)
    return out


def decode_blended_video(
    model: ExpressionModel, features: Sequence[np.ndarray | None], probabilities: Sequence[Probabilities], weight: float
) -> list[str | None]:
    """The app's per-frame decision with a blended set (labels of blended_video_expressions)."""
    return [None if e is None else e.label for e in blended_video_expressions(model, features, probabilities, weight)]


def blended_image_expression(model: ExpressionModel, x: np.ndarray | None, p: Probabilities, weight: float) -> Expression | None:
    """A still: the set's softmax of its ensemble scores × the network's raw probabilities."""
    if x is None:
        return None
    scores, _ = score_ensembles(model, initial_ensemble_state(model), x)
    custom = emission_probabilities(scores, model.hmm.temperature)
    own = RecogniserAnswer.of(model.labels, custom, model.labels[decode_label(custom, model.hmm.thresholds)])
    network = None if p is None else RecogniserAnswer.of(CANONICAL_LABELS, p, decide_canonical_frame(p))
    settings = DecisionSettings(blend_canonical=True, canonical_weight=weight)
    return decide_expression(DecisionState(), True, own, network, settings)[1]


def decide_blended_image(model: ExpressionModel, x: np.ndarray | None, p: Probabilities, weight: float) -> str | None:
    """A still: the set's softmax of its ensemble scores × the network's raw probabilities."""
    e = blended_image_expression(model, x, p, weight)
    return None if e is None else e.label


@dataclass(frozen=True)
class BlendPoint:
    """The objective at one weight: pooled interval F1 (None when no interval exists) and frame accuracy."""

    weight: float
    f1: float | None
    frame_accuracy: float

    def as_dict(self) -> dict[str, float | None]:
        return {"weight": self.weight, "f1": self.f1, "frame_accuracy": self.frame_accuracy}


@dataclass(frozen=True)
class BlendFit:
    """The chosen weight and the curve it was chosen from."""

    weight: float
    curve: tuple[BlendPoint, ...]
    objective: str = BLEND_OBJECTIVE

    def point(self, weight: float) -> BlendPoint:
        """The curve's point at ``weight`` (which must be on the grid)."""
        return next(p for p in self.curve if abs(p.weight - weight) < 1e-9)


def _interval_counts(decoded: list[str], truth: list[str]) -> IntervalCounts:
    t = np.arange(len(truth)) / _CV_FPS
    end = len(truth) / _CV_FPS
    det = frame_intervals(decoded, t, end)
    gt = frame_intervals(truth, t, end)
    return IntervalCounts(len(det), len(gt), len(match_intervals(det, gt, DEFAULT_MIN_IOU)))


def fit_blend_weight(
    recordings: Sequence[LabelledRecording],
    probabilities: Sequence[Probabilities],
    model: ExpressionModel,
    config: TrainConfig,
    grid: Sequence[float] = BLEND_GRID,
) -> BlendFit:
    """Choose W on held-out train frames (see the module docstring). ``probabilities[i]`` belongs to
    frame i of the recordings concatenated in order (None where the network gave none); ``model`` is
    the set trained on all of them, whose HMM smooths the held-out scores. Raises ValueError when
    the cross-validation gives nothing to score or does not say which frames it held out."""
    n_frames = sum(len(r.labels) for r in recordings)
    if len(probabilities) != n_frames:
        raise ValueError(f"{len(probabilities)} probability frames for {n_frames} training frames")
    layout = feature_layout(model.feature_schema, int(np.asarray(recordings[0].features).shape[1]))
    seqs = cross_validated_scores(recordings, model.labels, config, layout=layout)
    if not seqs:
        raise ValueError(f"cross-validation ({config.cv_folds} folds) held out no frames to fit the blend weight on")
    if any(s.frames is None for s in seqs):
        raise ValueError("the cross-validation does not say which frames it held out (ScoredSequence.frames); "
                         "update recognition.classify.train")
    a = transition_matrix(model.hmm.params, model.n_labels)
    played = []  # per sequence: (the set's answers, the network's answers or None, truth labels)
    for s in seqs:
        hs, cs = initial_hmm_state(model.n_labels), initial_canonical_smoother()
        custom, canonical = [], []
        for scores, f in zip(s.scores, s.frames):
            hs, i = hmm_step(model.hmm, a, hs, scores)
            custom.append(RecogniserAnswer.of(model.labels, hs.posterior, model.labels[i]))
            p = probabilities[int(f)]
            if p is None:
                canonical.append(None)
            else:
                cs, post, label = smooth_canonical(cs, p)
                canonical.append(RecogniserAnswer.of(CANONICAL_LABELS, post, label))
        played.append((custom, canonical, [model.labels[int(k)] for k in s.truth]))
    curve = []
    for w in grid:
        counts, right, total = IntervalCounts(), 0, 0
        settings = DecisionSettings(blend_canonical=True, canonical_weight=float(w))
        for custom, canonical, truth in played:
            decision, decoded = DecisionState(), []
            for rc, cn in zip(custom, canonical):
                decision, e = decide_expression(decision, True, rc, cn, settings)
                decoded.append(e.label)
            counts = counts + _interval_counts(decoded, truth)
            right += sum(d == t for d, t in zip(decoded, truth))
            total += len(truth)
        curve.append(BlendPoint(float(w), counts.scores().f1, right / total))
    best = max(curve, key=lambda p: (-1.0 if p.f1 is None else p.f1, p.frame_accuracy, -abs(p.weight - CANONICAL_PRIOR_WEIGHT)))
    return BlendFit(best.weight, tuple(curve))
