"""End-to-end training (training time only): region selection and PCA for wide appearance
features, standardisation, eq. 11 ensembles, cross-validated HMM fit, CV confusion.

Input transform (saved in the model, applied by inference): when the feature schema names the
`hog` / `lbp` blocks (``"v1:eq5+hog+lbp"``, as the server and the eval write it), their regions are
selected by eq. 6-8 (``recognition.features.selection``: multi-task logistic loss, l1,2 group
sparsity, one group per region and block); the geometric blocks are always kept. When the kept
features are still wider than ``pca_min_features``, they are standardised and projected on their
principal components ([0060]); the SVMs then act on k ≤ ``pca_components`` values instead of
~17.7k, which is what keeps training within its time bar. Narrow (geometric) feature sets get no
transform at all: the SVMs act on the standardised features exactly as before.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Sequence

import numpy as np

from .ensemble import EnsembleState, decay_weights, ensemble_scores, margins_of_input, svm_input, train_ensemble
from .fit import ScoredSequence, decode_sequences, fit_transition_params
from .hmm import HmmConfig, TransitionParams
from .model import ExpressionModel, InputTransform
from .svm import SvmConfig

__all__ = [
    "LabelledRecording",
    "TrainConfig",
    "FeatureBlockSpan",
    "feature_layout",
    "label_order",
    "select_features",
    "cross_validated_scores",
    "cv_confusion",
    "train_expression_model",
]

ProgressFn = Callable[[float, str], None]


@dataclass(frozen=True)
class LabelledRecording:
    """Frames of one recording, (n, d), and the label of each frame (n strings)."""

    features: np.ndarray
    labels: Sequence[str]


@dataclass(frozen=True)
class TrainConfig:
    """Training settings; those that shape the model land in it (beta, hmm) or in ``trainedWith``."""

    seed: int = 0  # the only source of randomness (pile shuffles)
    repeats: int = 3  # t of eq. 11: fresh random pile splits per expression
    svm: SvmConfig = field(default_factory=SvmConfig)
    beta: float = 0.01  # eq. 12 decay per conflicting frame; small, as the seed says
    temperature: float = 0.5  # softmax temperature (score units) for the HMM emission
    threshold: float = 0.5  # [0084] posterior threshold, the same for every expression
    cv_folds: int = 3  # contiguous blocks per recording; 0 or 1 skips the HMM fit
    sweeps: int = 3  # line-search sweeps over the four transition weights
    objective: str = "interval_f1"  # or "frame_accuracy"; what the line search maximises
    initial_params: TransitionParams = field(default_factory=TransitionParams)
    min_std: float = 1e-6  # a constant feature gets std 1, so it cannot divide by ~0 at run time
    # The numbers below ("F1") are mean macro interval F1 on the test takes of performers no test
    # gate scores (hopper seed 7, hopper and astronaut seed 11: `python -m
    # recognition.evaluation.tune`), sets handcrafted / hog+lbp / handcrafted+hog+lbp / cnn /
    # handcrafted+cnn. Three subjects: a difference under ~0.05 is noise.
    # Region selection (eq. 6-8) over the hog / lbp regions, when the schema names those blocks.
    # Kept for the per-frame cost (the browser computes only the HoG/LBP regions it keeps, and the
    # projection reads ~2.2k values instead of 17.6k) and as the seed's method, not for accuracy:
    # without it hog+lbp F1 0.80 vs 0.75 (0.78 vs 0.74 with the handcrafted blocks).
    select_regions: bool = True
    selection_lambda: float = 0.5  # eq. 6's lambda as a fraction of lambda_max (all groups zero)
    selection_iterations: int = 20  # FISTA steps (float32): enough to rank regions, not to converge
    # Strong-rule screening: FISTA runs on this fraction of the regions, those with the largest
    # gradient at W = 0 (the others would need lam below their score to become non-zero).
    selection_screen: float = 0.5
    min_regions: int = 16  # kept regions when fewer pass the norm threshold (best norms first)
    # PCA after standardisation when the SVM input would be wider than pca_min_features (schemas
    # naming their blocks, whose PCA is block-balanced) or pca_min_features_plain (any other
    # schema). Without it: handcrafted F1 0.68 vs 0.70, cnn 0.41 vs 0.56, handcrafted+cnn 0.49 vs
    # 0.70; hog+lbp 0.83 vs 0.75, but SVMs on ~2.2k selected values train 10x slower (33 vs 3.4 s
    # CPU on the bench's appearance case), far past the time bar.
    pca_min_features: int = 32
    pca_min_features_plain: int = 256
    pca_components: int = 64  # k at most (and at most frames - 1)
    pca_variance: float = 0.99  # or fewer components when they explain this fraction
    # Each block's standardised columns weighted by 1/sqrt(columns) before the PCA, so a 10-value
    # geometric block is not drowned by 13k appearance values: every block then has a total
    # variance of about 1. Without it: cnn F1 0.39 vs 0.56, handcrafted+cnn 0.42 vs 0.70; the
    # other sets within 0.01.
    pca_block_balance: bool = True
    # "none": the projected values as they come (with block balance their total variance is about
    # the number of blocks, so the SVM's lambda regularises as on a handful of standardised
    # features); "unit": scaled to unit variance on average; "whiten": each component unit
    # variance. Mean F1 over the five sets: none 0.69, unit 0.64 (better only on the hog+lbp sets,
    # 0.78-0.79 vs 0.74-0.75; cnn 0.42 vs 0.56), whiten 0.44.
    pca_scale: str = "none"


def label_order(recordings: Sequence[LabelledRecording], neutral_label: str) -> tuple[str, ...]:
    """Neutral first, then the other labels sorted, so the order does not depend on recording order."""
    seen = {str(s) for r in recordings for s in r.labels}
    if neutral_label not in seen:
        raise ValueError(f"no frames labelled {neutral_label!r}: the neutral state needs examples")
    others = sorted(seen - {neutral_label})
    if not others:
        raise ValueError("need at least one expression besides neutral")
    return (neutral_label, *others)


def _stack(recordings: Sequence[LabelledRecording], labels: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    index = {s: i for i, s in enumerate(labels)}
    xs, ys = [], []
    for r in recordings:
        x = np.asarray(r.features, dtype=np.float64)
        if x.ndim != 2 or x.shape[0] != len(r.labels):
            raise ValueError(f"recording has features {x.shape} but {len(r.labels)} labels")
        if not np.all(np.isfinite(x)):
            raise ValueError("training features contain non-finite values; drop those frames first")
        xs.append(x)
        ys.append(np.array([index[str(s)] for s in r.labels], dtype=np.int64))
    return np.vstack(xs), np.concatenate(ys)


@dataclass(frozen=True)
class FeatureBlockSpan:
    """One named block's place in the feature vector."""

    name: str
    offset: int
    size: int


_SCHEMA_RE = re.compile(r"^v(\d+):([A-Za-z0-9_]+(?:\+[A-Za-z0-9_]+)*)$")


def feature_layout(schema: str | int | float, n_features: int) -> tuple[FeatureBlockSpan, ...] | None:
    """The blocks of a ``"v<N>:block+block"`` schema (what the server and the eval write), or None
    when the schema is something else or its block sizes do not add up to ``n_features``."""
    from recognition.features.schema import block_size

    m = _SCHEMA_RE.match(schema) if isinstance(schema, str) else None
    if not m:
        return None
    spans, offset = [], 0
    for name in m.group(2).split("+"):
        try:
            size = block_size(name)
        except KeyError:
            return None
        spans.append(FeatureBlockSpan(name, offset, size))
        offset += size
    return tuple(spans) if offset == n_features else None


def _region_groups(layout: tuple[FeatureBlockSpan, ...]) -> tuple[list[np.ndarray], list[tuple[str, int]]]:
    """Feature-index groups of every hog / lbp region, and (block, region) of each."""
    from recognition.features.selection import hog_region_groups, lbp_region_groups

    groups, names = [], []
    for span in layout:
        if span.name in ("hog", "lbp"):
            local = hog_region_groups() if span.name == "hog" else lbp_region_groups()
            for r, idx in enumerate(local):
                groups.append(idx + span.offset)
                names.append((span.name, r))
    return groups, names


def select_features(
    x: np.ndarray, y: np.ndarray, n_labels: int, layout: tuple[FeatureBlockSpan, ...] | None, config: TrainConfig
) -> tuple[np.ndarray | None, dict[str, list[int]]]:
    """Eq. 6-8 region selection: (kept feature indices ascending, or None for all; kept regions per
    block). Every non-region feature is kept. The tasks are one-vs-rest per label, the features
    standardised on these frames, each group's penalty weighted by sqrt(its size)."""
    from recognition.features.selection import group_scores_at_zero, select_groups

    if layout is None or not config.select_regions:
        return None, {}
    groups, names = _region_groups(layout)
    if not groups:
        return None, {}
    cols = np.concatenate(groups)
    xa = np.empty((x.shape[0], cols.size), dtype=np.float32)
    for a in range(0, cols.size, 256):  # column slices that stay in cache; per column the arithmetic
        part = x[:, cols[a : a + 256]]  # of mean() and std(), so the result is the same to the bit
        part -= np.add.reduce(part, axis=0) / x.shape[0]
        std = np.sqrt(np.add.reduce(np.square(part), axis=0) / x.shape[0])
        part /= np.where(std > config.min_std, std, 1.0)
        xa[:, a : a + 256] = part
    local, off = [], 0
    for g in groups:
        local.append(np.arange(off, off + g.size))
        off += g.size
    tasks = np.where(y[:, None] == np.arange(n_labels)[None, :], 1.0, -1.0)
    gw = np.sqrt([float(g.size) for g in groups])
    score0 = group_scores_at_zero(xa, tasks, local, gw, dtype=np.float32)
    lam = config.selection_lambda * float(np.max(score0))
    n_screen = max(1, min(len(groups), int(math.ceil(config.selection_screen * len(groups)))))
    cand = np.sort(np.argsort(-score0, kind="stable")[:n_screen])
    cand_cols = np.concatenate([local[j] for j in cand])
    cand_local, off = [], 0
    for j in cand:
        cand_local.append(np.arange(off, off + local[j].size))
        off += local[j].size
    sel = select_groups(
        xa[:, cand_cols], tasks, cand_local, lam=lam, max_iter=config.selection_iterations, tol=0.0,
        group_weights=gw[cand], dtype=np.float32,
    )
    kept = [int(cand[j]) for j in sel.selected]
    want = min(config.min_regions, len(groups))
    if len(kept) < want:  # too few passed: the best by final norm, then by score at zero
        norms = np.zeros(len(groups))
        norms[cand] = sel.group_norms / gw[cand]
        order = np.lexsort((np.arange(len(groups)), -score0, -norms))
        kept = sorted(int(j) for j in order[:want])
    mask = np.ones(x.shape[1], dtype=bool)
    mask[cols] = False
    for j in kept:
        mask[groups[j]] = True
    regions: dict[str, list[int]] = {}
    for j in kept:
        regions.setdefault(names[j][0], []).append(names[j][1])
    return np.flatnonzero(mask), regions


def _pca(
    z: np.ndarray, config: TrainConfig, column_weights: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """(projection mean (d,), components (k, d)) of standardised frames z (n, d), via the n × n
    Gram matrix (n ≪ d). Signs fixed (largest |entry| of each component positive) so the result
    does not depend on the eigensolver's sign choice."""
    n = z.shape[0]
    mean = z.mean(axis=0)
    zc = z - mean
    if column_weights is not None:
        zc = zc * column_weights
    evals, evecs = np.linalg.eigh(zc @ zc.T)
    evals, evecs = evals[::-1], evecs[:, ::-1]
    positive = evals > max(float(evals[0]), 1e-300) * 1e-10
    evals, evecs = evals[positive], evecs[:, positive]
    cum = np.cumsum(evals) / np.sum(evals)
    k = int(np.searchsorted(cum, config.pca_variance - 1e-12) + 1)
    k = max(1, min(k, config.pca_components, n - 1, evals.size))
    s = np.sqrt(evals[:k])
    comps = (evecs[:, :k].T @ zc) / s[:, None]  # orthonormal rows
    big = np.argmax(np.abs(comps), axis=1)
    comps *= np.where(comps[np.arange(k), big] < 0, -1.0, 1.0)[:, None]
    var = evals[:k] / n  # variance of each projected value
    if config.pca_scale == "whiten":
        comps /= np.sqrt(var)[:, None]
    elif config.pca_scale == "unit":
        comps /= math.sqrt(float(np.mean(var)))
    elif config.pca_scale != "none":
        raise ValueError(f"pca_scale must be 'unit', 'whiten' or 'none', got {config.pca_scale!r}")
    if column_weights is not None:
        comps = comps * column_weights
    # C order, as after a JSON round trip: the same products then round the same way.
    return np.ascontiguousarray(mean), np.ascontiguousarray(comps)


def _block_weights(
    layout: tuple[FeatureBlockSpan, ...] | None, selected: np.ndarray | None, n_features: int
) -> np.ndarray | None:
    """1/sqrt(kept columns of its block) for each kept column, so each block has unit total variance."""
    if layout is None:
        return None
    idx = np.arange(n_features) if selected is None else selected
    block = np.empty(idx.size, dtype=np.int64)
    for b, span in enumerate(layout):
        block[(idx >= span.offset) & (idx < span.offset + span.size)] = b
    counts = np.bincount(block, minlength=len(layout))
    return 1.0 / np.sqrt(counts[block])


def _fit_input(
    x: np.ndarray,
    selected: np.ndarray | None,
    layout: tuple[FeatureBlockSpan, ...] | None,
    config: TrainConfig,
) -> tuple[InputTransform | None, np.ndarray, np.ndarray, np.ndarray]:
    """Standardisation and (for wide inputs) PCA on these frames: (transform, mean, std, SVM input)."""
    xs = x if selected is None else x[:, selected]
    mean = xs.mean(axis=0)
    std = xs.std(axis=0)
    std = np.where(std > config.min_std, std, 1.0)
    z = (xs - mean) / std
    limit = config.pca_min_features if layout is not None else config.pca_min_features_plain
    if xs.shape[1] <= limit or x.shape[0] < 3:
        if selected is None:
            return None, mean, std, z
        return InputTransform(x.shape[1], selected=selected), mean, std, z
    weights = _block_weights(layout, selected, x.shape[1]) if config.pca_block_balance else None
    pmean, comps = _pca(z, config, weights)
    t = InputTransform(x.shape[1], selected=selected, projection_mean=pmean, components=comps)
    return t, mean, std, (z - pmean) @ comps.T


def _fit_model(
    x: np.ndarray,
    y: np.ndarray,
    labels: tuple[str, ...],
    config: TrainConfig,
    params: TransitionParams,
    schema: str | int | float,
    layout: tuple[FeatureBlockSpan, ...] | None = None,
) -> tuple[ExpressionModel, dict[str, list[int]]]:
    """Every fitted step — region selection, standardisation, PCA, the ensembles — on these frames
    and nothing else: (model, kept regions per block). Cross-validation calls it on each fold's
    training frames, so no fitted transform has seen the frames that fold scores."""
    missing = [labels[i] for i in range(len(labels)) if not np.any(y == i)]
    if missing:
        raise ValueError(f"no training frames for {missing} (too few frames for {config.cv_folds} folds?)")
    selected, regions = select_features(x, y, len(labels), layout, config)
    transform, mean, std, feats = _fit_input(x, selected, layout, config)
    w, b, start, weights = train_ensemble(
        feats, y, len(labels), repeats=config.repeats, seed=config.seed, svm=config.svm
    )
    thresholds = np.full(len(labels), config.threshold)
    thresholds[0] = 0.0
    model = ExpressionModel(
        labels=labels,
        feature_schema=schema,
        mean=mean,
        std=std,
        svm_w=w,
        svm_b=b,
        svm_start=start,
        initial_weights=weights,
        hmm=HmmConfig(params, thresholds, config.temperature),
        beta=config.beta,
        transform=transform,
    )
    return model, regions


def cross_validated_scores(
    recordings: Sequence[LabelledRecording],
    labels: tuple[str, ...],
    config: TrainConfig,
    *,
    layout: tuple[FeatureBlockSpan, ...] | None = None,
    progress: ProgressFn | None = None,
) -> list[ScoredSequence]:
    """Held-out ensemble scores for the HMM fit, one sequence per fold.

    Each recording is cut into ``cv_folds`` contiguous blocks; fold f trains on every other block
    of every recording. Its held-out blocks are played as one session (fresh weights, online decay
    included): the held-out frames of all-neutral recordings are replayed before, between and after
    the other blocks, because the seed assumes neutral frames between expressions, a demonstration
    recording holds one expression only, and neutral stretches cut short would reward leaving
    neutral at the slightest evidence (reusing frames is harmless: they are still held out).
    Contiguous blocks rather
    than shuffled frames, because neighbouring frames are near-duplicates and would leak.

    Every fitted transform (region selection, standardisation, PCA) is refitted on each fold's
    training frames (``_fit_model``): a selection fitted on all frames would have chosen regions
    for how they separate the held-out frames too, and the confusion would flatter the model.
    Each sequence's ``frames`` are the indices of its frames into the recordings concatenated.
    """
    k = config.cv_folds
    blocks, neutral_rec = [], []
    xs, ys = [], []
    offset = 0
    for r in recordings:
        x, y = _stack([r], labels)
        xs.append(x)
        ys.append(y)
        blocks.append([offset + b for b in np.array_split(np.arange(len(y)), k)])
        neutral_rec.append(bool(np.all(y == 0)))
        offset += len(y)
    x_all, y_all = np.vstack(xs), np.concatenate(ys)
    out: list[ScoredSequence] = []
    for f in range(k):
        others = [bl[f] for bl, neu in zip(blocks, neutral_rec) if not neu and bl[f].size]
        neutral = np.concatenate([bl[f] for bl, neu in zip(blocks, neutral_rec) if neu] + [np.zeros(0, np.int64)])
        order = [neutral]
        for blk in others:
            order += [blk, neutral]
        held = np.concatenate(order).astype(np.int64)
        if held.size == 0:
            continue
        train_mask = np.ones(len(y_all), dtype=bool)
        train_mask[held] = False
        if progress is not None:
            progress(f / k, f"cross-validation fold {f + 1} of {k}")
        model, _ = _fit_model(x_all[train_mask], y_all[train_mask], labels, config, config.initial_params, "cv", layout)
        # The transform is the same for every frame: apply it to all held-out frames at once and
        # run the online part (margins, scores, decay: ensemble_step's arithmetic) frame by frame.
        inputs = svm_input(model, x_all[held])
        state = EnsembleState(model.initial_weights.copy())
        scores = np.empty((held.size, len(labels)))
        for row in range(held.size):
            margins = margins_of_input(model, inputs[row])
            scores[row] = ensemble_scores(model, state, margins)
            state = decay_weights(model, state, margins, scores[row])
        out.append(ScoredSequence(scores, y_all[held], held))
    return out


def cv_confusion(
    sequences: Sequence[ScoredSequence], hmm: HmmConfig, n_labels: int
) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame confusion (L, L) of the smoothed, thresholded labels decoded with ``hmm`` on the
    held-out sequences (rows true label, columns predicted, model label order), and per-label recall
    (NaN where a label has no held-out frames)."""
    conf = np.zeros((n_labels, n_labels), dtype=np.int64)
    for seq, decoded in zip(sequences, decode_sequences(list(sequences), hmm)):
        np.add.at(conf, (np.asarray(seq.truth, dtype=np.int64), decoded), 1)
    totals = conf.sum(axis=1)
    recall = np.where(totals > 0, np.diag(conf) / np.maximum(totals, 1), np.nan)
    return conf, recall


def train_expression_model(
    recordings: Sequence[LabelledRecording],
    *,
    feature_schema: str | int | float,
    neutral_label: str = "neutral",
    config: TrainConfig = TrainConfig(),
    progress: ProgressFn | None = None,
) -> ExpressionModel:
    """Train a complete model from labelled recordings (deterministic for ``config.seed``).

    With ``cv_folds >= 2`` the four transition weights are fitted on held-out blocks (every fold
    fits its own region selection, standardisation and PCA on its training frames), and the
    per-frame confusion of the held-out frames at the fitted weights lands in ``trainedWith``
    (``cvConfusion``, ``cvRecall``); the final model (region selection when the schema names hog /
    lbp blocks, transforms, ensembles) is fitted on all frames.
    ``progress(fraction, stage)`` is called with fractions rising from 0 to 1.
    """

    def report(fraction: float, stage: str) -> None:
        if progress is not None:
            progress(float(min(max(fraction, 0.0), 1.0)), stage)

    labels = label_order(recordings, neutral_label)
    x, y = _stack(recordings, labels)
    layout = feature_layout(feature_schema, x.shape[1])
    report(0.0, "preparing the frames")
    params = config.initial_params
    cv: dict[str, Any] = {}
    if config.cv_folds >= 2:
        thresholds = np.full(len(labels), config.threshold)
        thresholds[0] = 0.0
        seqs = cross_validated_scores(
            recordings,
            labels,
            config,
            layout=layout,
            progress=lambda f, stage: report(0.1 + 0.6 * f, stage),
        )
        report(0.7, "fitting the HMM transitions")
        params, acc, base = fit_transition_params(
            seqs, thresholds, config.temperature, start=config.initial_params, sweeps=config.sweeps, objective=config.objective
        )
        conf, recall = cv_confusion(seqs, HmmConfig(params, thresholds, config.temperature), len(labels))
        cv = {
            "cvObjective": config.objective,
            "cvScore": acc,
            "cvScoreAtStart": base,
            "cvConfusion": [[int(v) for v in row] for row in conf],
            "cvRecall": {s: float(recall[i]) for i, s in enumerate(labels) if math.isfinite(recall[i])},
        }
    report(0.8, "training the final model")
    model, regions = _fit_model(x, y, labels, config, params, feature_schema, layout)
    trained_with = {
        "seed": config.seed,
        "t": config.repeats,
        "svmLambda": config.svm.lam,
        "svmIterations": config.svm.iterations,
        "cvFolds": config.cv_folds,
        "sweeps": config.sweeps,
        "framesPerLabel": {s: int(np.sum(y == i)) for i, s in enumerate(labels)},
        **cv,
    }
    if regions:
        trained_with["selectedRegions"] = regions
    if model.transform is not None and model.transform.components is not None:
        trained_with["pcaComponents"] = int(model.transform.components.shape[0])
    report(1.0, "done")
    return replace(model, trained_with=trained_with)
