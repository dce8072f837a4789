"""eval:retarget's seed 002 measures (training/characters/retarget_eval.py): intensity agreement
over a recording and the jitter of whole recordings."""

from __future__ import annotations

import numpy as np

from recognition.canonical.labels import CANONICAL_LABELS
from training.characters.retarget_eval import intensity_agreement, sequence_jitter, subject_neutrals

JOY = CANONICAL_LABELS.index("joy")


def _queries(joy: np.ndarray, source="clip.mp4") -> list[dict]:
    out = []
    for i, p in enumerate(joy):
        e = np.full(7, (1 - p) / 6)
        e[JOY] = p
        out.append({"source": f"{source}@{i * 33}", "label": "joy", "subject": "s", "expression": e.tolist(), "eq5": [1.0] * 10})
    return out


def test_a_character_that_follows_the_performers_intensity_agrees_and_one_that_does_not_does_not():
    joy = np.linspace(0.1, 0.9, 12)
    queries = _queries(joy)
    following = np.full((12, 7), 0.05)
    following[:, JOY] = 0.2 + 0.7 * joy
    stuck = np.full((12, 7), 0.05)
    stuck[:, JOY] = 0.7 + 0.01 * np.sin(np.arange(12))
    assert intensity_agreement(queries, following)["per_label"]["joy"] > 0.99
    assert abs(intensity_agreement(queries, stuck)["per_label"]["joy"]) < 0.5
    # Stills (one frame per file) are no recording: nothing to correlate.
    stills = [dict(q, source=f"s{i}.png@0") for i, q in enumerate(queries)]
    assert intensity_agreement(stills, following) == {"overall": None, "per_label": {}}


def test_jitter_of_whole_recordings_is_at_rest_and_across_the_decided_swaps():
    calm = {"controls": [[0.0, 0.0]] * 5 + [[1.0, 1.0]] * 5, "keys": ["neutral"] * 5 + ["joy"] * 5}
    eased = {"controls": [[0.0, 0.0]] * 5 + [[k / 5, k / 5] for k in range(1, 6)], "keys": ["neutral"] * 5 + ["joy"] * 5}
    popped, spread = sequence_jitter([calm]), sequence_jitter([eased])
    assert popped["at_rest"] == 0 and spread["at_rest"] == 0
    assert popped["peak_across_swaps"] == 1.0 and spread["peak_across_swaps"] == 0.2
    assert sequence_jitter([]) is None


def test_each_subjects_neutral_is_the_mean_of_its_neutral_queries():
    qs = [{"subject": "a", "label": "neutral", "eq5": [1.0] * 10}, {"subject": "a", "label": "neutral", "eq5": [3.0] * 10},
          {"subject": "a", "label": "joy", "eq5": [9.0] * 10}]
    assert subject_neutrals(qs) == {"a": [2.0] * 10}
