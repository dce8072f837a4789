"""Seed 002 §4.3's key-frame transition and the jitter measure (recognition/retrieval/transitions.py), and their shared vectors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from recognition import vectors_transitions
from recognition.retrieval.transitions import DEFAULT_TRANSITION_FRAMES, TransitionState, jitter, run_transitions, transition_step

CASES = vectors_transitions.build_vectors()["cases"]


def _inputs(case):
    i = case["inputs"]
    return [f["key"] for f in i], [f["target"] for f in i], [f["smoothed"] for f in i], [f["frames"] for f in i]


def test_vectors_file_is_current():
    committed = vectors_transitions.OUTPUT.read_text()
    assert committed == vectors_transitions.render(vectors_transitions.build_vectors()), f"run {vectors_transitions.GENERATOR}"


def test_the_vectors_cover_what_the_rule_promises():
    names = " | ".join(c["name"] for c in CASES)
    for what in ("a swap", "during a transition", "moving target", "N = 0", "N = 1", "first frame"):
        assert what in names
    doc = json.loads(vectors_transitions.OUTPUT.read_text())
    assert doc["version"] == vectors_transitions.VERSION and doc["jitterWindow"] == DEFAULT_TRANSITION_FRAMES


def _transitions(keys, targets, ns):
    """(change frame, N) of every transition the rule starts: a key change after the first frame, N > 0, the same controls."""
    return [(t, int(ns[t])) for t in range(1, len(keys)) if keys[t] != keys[t - 1] and ns[t] >= 1 and len(targets[t]) == len(targets[t - 1])]


@pytest.mark.parametrize("case", CASES, ids=lambda c: c["name"])
def test_a_transition_is_a_line_from_the_value_shown_that_reaches_the_target(case):
    keys, targets, smoothed, ns = _inputs(case)
    out, progress = run_transitions(keys, targets, smoothed, ns)
    for t0, n in _transitions(keys, targets, ns):
        start = out[t0 - 1]
        for k in range(1, n + 1):
            t = t0 + k - 1
            if t >= len(keys) or (k > 1 and keys[t] != keys[t - 1]) or ns[t] < 1:
                break  # restarted or turned off: checked from its own change
            target, prev_target = np.asarray(targets[t]), np.asarray(targets[t - 1])
            step = np.abs(out[t] - out[t - 1])
            # Never more than 1/N of the way a frame, plus what the target itself moved.
            bound = np.abs(target - start) / n + np.abs(target - prev_target)
            assert np.all(step <= bound + 1e-12), (t, step, bound)
            assert progress[t] == pytest.approx(k / n)
            if k == n:
                assert np.array_equal(out[t], target)  # reaches it exactly


@pytest.mark.parametrize("case", CASES, ids=lambda c: c["name"])
def test_outside_transitions_the_smoothing_passes_through(case):
    keys, targets, smoothed, ns = _inputs(case)
    out, progress = run_transitions(keys, targets, smoothed, ns)
    assert progress[0] == 0 and np.array_equal(out[0], smoothed[0])  # the first frame never transitions
    for t, p in enumerate(progress):
        if p == 0:
            assert np.array_equal(out[t], smoothed[t])


def test_n_zero_is_the_smoothing_and_n_one_jumps_to_the_target():
    keys, targets, smoothed, _ = _inputs(CASES[0])
    out, progress = run_transitions(keys, targets, smoothed, 0)
    assert all(np.array_equal(o, s) for o, s in zip(out, smoothed)) and not any(progress)
    out, progress = run_transitions(keys, targets, smoothed, 1)
    change = keys.index("surprise")
    assert progress[change] == 1 and np.array_equal(out[change], targets[change])


def test_a_change_mid_transition_restarts_from_the_value_shown():
    s, shown, _ = transition_step(TransitionState(), "joy", [1.0], [1.0])
    s, a, _ = transition_step(s, "surprise", [0.0], [0.5])
    assert a == pytest.approx([0.8])
    s, b, p = transition_step(s, "anger", [0.5], [0.3])
    assert p == pytest.approx(1 / 5) and b == pytest.approx([0.8 + (0.5 - 0.8) / 5])


def test_another_number_of_controls_starts_afresh():
    s, _, _ = transition_step(TransitionState(), "joy", [1.0, 0.0], [1.0, 0.0])
    s, out, p = transition_step(s, "surprise", [0.0, 1.0, 0.5], [0.1, 0.9, 0.5])
    assert p == 0 and out == pytest.approx([0.1, 0.9, 0.5])


def test_jitter_is_the_mean_change_per_control_in_and_out_of_swap_windows():
    controls = [[0.0, 0.0], [0.0, 0.2], [1.0, 0.2], [1.0, 0.4], [1.0, 0.4], [1.0, 0.4]]
    keys = ["a", "a", "b", "b", "b", "b"]
    j = jitter(controls, keys, window=2)
    # Δ per frame (mean over the two controls): 0.1, 0.5, 0.1, 0, 0; the swap at frame 2 covers frames 2 and 3.
    assert j["across_swaps"] == pytest.approx((0.5 + 0.1) / 2)
    assert j["at_rest"] == pytest.approx((0.1 + 0 + 0) / 3)
    assert j["peak_across_swaps"] == pytest.approx(0.5)
    assert jitter(controls, ["a"] * 6)["across_swaps"] is None
    with pytest.raises(ValueError, match="one controls vector per key"):
        jitter(controls, keys[:3])


def _closed_loop(keys, targets, n, alpha=vectors_transitions.SMOOTHER_ALPHA):
    """The app's loop with an exponential stand-in for One Euro, seeded with the value shown."""
    state, shown, outs = TransitionState(), None, []
    for k, t in zip(keys, targets):
        t = np.asarray(t)
        s = t if shown is None else shown + alpha * (t - shown)
        state, shown, _ = transition_step(state, k, t, s, n)
        outs.append(shown)
    return outs


def _synthetic(keys, seed):
    rng = np.random.default_rng(seed)
    poses = {"joy": rng.uniform(0, 1, 8), "surprise": rng.uniform(0, 1, 8)}
    return [np.clip(poses[k] + rng.uniform(-0.01, 0.01, 8), 0, 1) for k in keys]


def test_interpolation_lowers_jitter_across_a_flickering_swap():
    # Near a swap the retrieved label flips back and forth for a few frames before it settles.
    keys = ["joy"] * 10 + ["surprise", "joy", "surprise", "joy", "surprise"] + ["surprise"] * 15
    targets = _synthetic(keys, 0)
    with_, without = jitter(_closed_loop(keys, targets, 5), keys), jitter(_closed_loop(keys, targets, 0), keys)
    assert with_["across_swaps"] < 0.75 * without["across_swaps"]
    assert with_["peak_across_swaps"] < without["peak_across_swaps"]
    assert with_["at_rest"] == pytest.approx(without["at_rest"], rel=0.5)  # at rest it is the smoothing either way


def test_on_a_clean_swap_interpolation_lowers_the_peak_not_the_mean():
    # The mean |Δ| of a monotone swap over a fixed window is its distance ÷ the window however it is
    # spread: what the five frames buy on a clean swap is the largest step (no pop).
    keys = ["joy"] * 10 + ["surprise"] * 15
    targets = _synthetic(keys, 1)
    with_, without = jitter(_closed_loop(keys, targets, 5), keys), jitter(_closed_loop(keys, targets, 0), keys)
    assert with_["peak_across_swaps"] < 0.5 * without["peak_across_swaps"]
    assert with_["across_swaps"] == pytest.approx(without["across_swaps"], rel=0.1)
