"""Scores of seed 000 [0076]–[0078] and DESIGN §7: interval precision, recall, F1 and C-Ratio for
videos; accuracy and the confusion matrix for images.

Matching. A detected interval is correct when it overlaps a ground-truth interval of the same label
with IoU ≥ 0.5. Matching is one to one: all same-label pairs at or above the threshold are taken
greedily by IoU, highest first (ties: earlier detection, then earlier truth), each detection and
each ground-truth interval used at most once. Because detections of one video are disjoint (one
label at a time) and so are its truths, a detection can reach IoU ≥ 0.5 with two truths — or a truth
with two detections — only at exactly 0.5 with both, so the greedy order matters only there.

Counts per label: D detected intervals, G ground-truth intervals, M matched pairs. Then

    precision = M / D        recall = M / G        F1 = 2M / (D + G)
    C-Ratio   = (D − M) / G  (detections matching no ground truth ÷ ground-truth intervals)

Empty cases give ``None`` (JSON null), never a crash or a made-up number: precision when D = 0,
recall and C-Ratio when G = 0, F1 when D + G = 0. F1 = 2M/(D+G) equals the harmonic mean of
precision and recall whenever both exist, and is 0 (not undefined) when exactly one side is empty —
detecting nothing of an expression that was performed is a plain failure.

Macro scores average each metric over the labels where it is defined (``None`` if none is). Pooled
("micro") scores add the counts of all labels first.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from .intervals import Interval, interval_iou
from .labels import NEUTRAL, normalise_label

__all__ = [
    "DEFAULT_MIN_IOU",
    "Match",
    "match_intervals",
    "IntervalCounts",
    "IntervalScores",
    "count_intervals",
    "add_counts",
    "macro_scores",
    "pooled_counts",
    "Confusion",
    "confusion_matrix",
]

DEFAULT_MIN_IOU = 0.5
# Times such as k/30 s are not exact in binary, so an IoU that is exactly 0.5 on paper can come out
# as 0.4999999999999999; the slack keeps "≥ 0.5" meaning what it says.
_IOU_SLACK = 1e-9


@dataclass(frozen=True)
class Match:
    """Detection ``detected`` (index into the detections) matched to truth ``truth`` with ``iou``."""

    detected: int
    truth: int
    iou: float


def match_intervals(
    detected: Sequence[Interval], truth: Sequence[Interval], min_iou: float = DEFAULT_MIN_IOU
) -> list[Match]:
    """One-to-one greedy matching (see the module docstring) of one video's detections to its
    ground truth; only same-label pairs with IoU ≥ ``min_iou`` qualify. Sorted by detection index."""
    candidates = []
    for i, d in enumerate(detected):
        for j, g in enumerate(truth):
            if d.label != g.label:
                continue
            iou = interval_iou(d, g)
            if iou > 0 and iou >= min_iou - _IOU_SLACK:
                candidates.append((-iou, d.start_s, g.start_s, i, j, iou))
    candidates.sort()
    used_d: set[int] = set()
    used_g: set[int] = set()
    out = []
    for *_, i, j, iou in candidates:
        if i not in used_d and j not in used_g:
            used_d.add(i)
            used_g.add(j)
            out.append(Match(i, j, iou))
    return sorted(out, key=lambda m: m.detected)


@dataclass(frozen=True)
class IntervalScores:
    """Precision, recall, F1 and C-Ratio; ``None`` where undefined (see the module docstring)."""

    precision: float | None
    recall: float | None
    f1: float | None
    c_ratio: float | None

    def as_dict(self) -> dict[str, float | None]:
        """``{"precision", "recall", "f1", "c_ratio"}`` for JSON."""
        return {"precision": self.precision, "recall": self.recall, "f1": self.f1, "c_ratio": self.c_ratio}


@dataclass(frozen=True)
class IntervalCounts:
    """Interval counts of one label (or pooled): detections, ground-truth intervals, matched pairs."""

    detected: int = 0
    ground_truth: int = 0
    matched: int = 0

    def __add__(self, other: IntervalCounts) -> IntervalCounts:
        return IntervalCounts(
            self.detected + other.detected, self.ground_truth + other.ground_truth, self.matched + other.matched
        )

    @property
    def unmatched_detections(self) -> int:
        """Detections that matched no ground-truth interval (the C-Ratio numerator)."""
        return self.detected - self.matched

    def scores(self) -> IntervalScores:
        """The four metrics from these counts."""
        d, g, m = self.detected, self.ground_truth, self.matched
        return IntervalScores(
            precision=m / d if d else None,
            recall=m / g if g else None,
            f1=2 * m / (d + g) if d + g else None,
            c_ratio=(d - m) / g if g else None,
        )


def count_intervals(
    detected: Sequence[Interval],
    truth: Sequence[Interval],
    matches: Sequence[Match] | None = None,
    labels: Iterable[str] = (),
    min_iou: float = DEFAULT_MIN_IOU,
) -> dict[str, IntervalCounts]:
    """Per-label counts for one video, sorted by label. ``matches`` defaults to
    ``match_intervals(detected, truth, min_iou)``; ``labels`` adds labels to report even with zero
    counts (e.g. every expression the subject trained). Neutral never appears."""
    if matches is None:
        matches = match_intervals(detected, truth, min_iou)
    d: dict[str, int] = {}
    g: dict[str, int] = {}
    m: dict[str, int] = {}
    for iv in detected:
        d[iv.label] = d.get(iv.label, 0) + 1
    for iv in truth:
        g[iv.label] = g.get(iv.label, 0) + 1
    for mt in matches:
        lab = detected[mt.detected].label
        m[lab] = m.get(lab, 0) + 1
    names = (set(d) | set(g) | {normalise_label(x) for x in labels}) - {NEUTRAL}
    return {n: IntervalCounts(d.get(n, 0), g.get(n, 0), m.get(n, 0)) for n in sorted(names)}


def add_counts(*per_label: Mapping[str, IntervalCounts]) -> dict[str, IntervalCounts]:
    """Label-wise sum of several per-label count tables (videos, or subjects), sorted by label."""
    out: dict[str, IntervalCounts] = {}
    for table in per_label:
        for lab, c in table.items():
            out[lab] = out.get(lab, IntervalCounts()) + c
    return dict(sorted(out.items()))


def pooled_counts(per_label: Mapping[str, IntervalCounts]) -> IntervalCounts:
    """All labels' counts added together (for the pooled, "micro" scores)."""
    total = IntervalCounts()
    for c in per_label.values():
        total = total + c
    return total


def macro_scores(per_label: Mapping[str, IntervalCounts]) -> IntervalScores:
    """Each metric averaged over the labels where it is defined; ``None`` where no label defines it."""
    scores = [c.scores() for c in per_label.values()]

    def mean(values: list[float | None]) -> float | None:
        defined = [v for v in values if v is not None]
        return sum(defined) / len(defined) if defined else None

    return IntervalScores(
        precision=mean([s.precision for s in scores]),
        recall=mean([s.recall for s in scores]),
        f1=mean([s.f1 for s in scores]),
        c_ratio=mean([s.c_ratio for s in scores]),
    )


@dataclass(frozen=True)
class Confusion:
    """Image confusion matrix: ``matrix[i][j]`` = images of true ``labels[i]`` predicted
    ``labels[j]``. ``labels`` are sorted and always include neutral. ``no_prediction`` counts, per
    true label, images that got no prediction (no face found); they count as wrong."""

    labels: tuple[str, ...]
    matrix: tuple[tuple[int, ...], ...]
    no_prediction: Mapping[str, int] = field(default_factory=dict)

    @property
    def total(self) -> int:
        """Number of images, unpredicted ones included."""
        return sum(map(sum, self.matrix)) + sum(self.no_prediction.values())

    @property
    def correct(self) -> int:
        """Images whose prediction equals their label."""
        return sum(self.matrix[i][i] for i in range(len(self.labels)))

    @property
    def accuracy(self) -> float | None:
        """correct ÷ total; ``None`` with no images."""
        return self.correct / self.total if self.total else None

    def __add__(self, other: Confusion) -> Confusion:
        labels = tuple(sorted(set(self.labels) | set(other.labels)))
        pos = {lab: k for k, lab in enumerate(labels)}
        grid = [[0] * len(labels) for _ in labels]
        for conf in (self, other):
            for i, ti in enumerate(conf.labels):
                for j, pj in enumerate(conf.labels):
                    grid[pos[ti]][pos[pj]] += conf.matrix[i][j]
        missing = dict(self.no_prediction)
        for lab, n in other.no_prediction.items():
            missing[lab] = missing.get(lab, 0) + n
        return Confusion(labels, tuple(map(tuple, grid)), dict(sorted(missing.items())))

    def as_dict(self) -> dict:
        """``{"labels", "matrix", "no_prediction"}`` for JSON (rows = truth, columns = prediction)."""
        return {"labels": list(self.labels), "matrix": [list(r) for r in self.matrix], "no_prediction": dict(self.no_prediction)}


def confusion_matrix(truth: Sequence[str], predicted: Sequence[str | None], labels: Iterable[str] = ()) -> Confusion:
    """Confusion of true against predicted image labels (both normalised here; ``None`` = no
    prediction). ``labels`` adds rows/columns that may not occur (e.g. the subject's trained set)."""
    if len(truth) != len(predicted):
        raise ValueError(f"{len(truth)} true labels but {len(predicted)} predictions")
    t = [normalise_label(x) for x in truth]
    p = [None if x is None else normalise_label(x) for x in predicted]
    names = tuple(sorted(set(t) | {x for x in p if x is not None} | {normalise_label(x) for x in labels} | {NEUTRAL}))
    pos = {lab: k for k, lab in enumerate(names)}
    grid = [[0] * len(names) for _ in names]
    missing: dict[str, int] = {}
    for ti, pi in zip(t, p):
        if pi is None:
            missing[ti] = missing.get(ti, 0) + 1
        else:
            grid[pos[ti]][pos[pi]] += 1
    return Confusion(names, tuple(map(tuple, grid)), dict(sorted(missing.items())))
