"""Writes tests/vectors/transitions.v1.json: the shared reference of seed 002's key-frame transition
and of the jitter the evaluation reports (recognition/retrieval/transitions.py;
web/src/rig/keyTransition.test.ts checks the TypeScript port).

Run ``python -m recognition.vectors_transitions`` from the repo root (``--check`` only compares).
Inputs are rounded to 9 significant digits before use and outputs when written.

Each case is a sequence of frames {key, target, smoothed, frames}: the retrieved entry's label,
its raw controls, what the smoothing gives that frame, and N. ``smoothed`` comes from a closed-loop
stand-in for the app's One Euro filter (an exponential smoother seeded with the value shown the
frame before, as retargetStep seeds One Euro), so the hand-overs in the vectors are as seamless as
in the app; the transition rule takes it as given. Targets carry a little seeded noise (the
neighbouring entries of one label differ a little).

Layout: {format, version, generator, tolerance: {abs, rel}, smoother: {alpha}, jitterWindow,
cases: [{name, inputs: [{key, target, smoothed, frames}], expect: {controls: [[…]], progress: […],
jitter: {atRest, acrossSwaps, peakAcrossSwaps}}}]}. Match: |actual − expected| ≤ abs + rel·|expected|
(the app keeps its controls in float32).
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from .retrieval.transitions import DEFAULT_TRANSITION_FRAMES, TransitionState, jitter, run_transitions, transition_step
from .vectors_file import render, vectors_main

FORMAT = "mimic.transitions-vectors"
VERSION = 1
GENERATOR = "python -m recognition.vectors_transitions"
OUTPUT = Path(__file__).resolve().parent.parent / "tests" / "vectors" / "transitions.v1.json"
TOLERANCE = {"abs": 1e-6, "rel": 1e-6}
#: The stand-in smoother's gain per frame (One Euro moves about half way on the first frame of a jump at 30 fps).
SMOOTHER_ALPHA = 0.5
NOISE = 0.01

#: Key poses (three controls) and one of another character (four).
POSES: dict[str, list[float]] = {
    "neutral": [0.0, 0.1, 0.0],
    "joy": [0.9, 0.2, 0.1],
    "surprise": [0.1, 0.8, 0.7],
    "anger": [0.4, 0.0, 0.9],
    "other:surprise": [0.2, 0.9, 0.6, 0.3],
}


def r9(v: float) -> float:
    return float(f"{v:.9g}")


def _r9s(v: Any) -> Any:
    return [r9(float(x)) for x in v]


def _targets(keys: list[str], seed: int, ramp: dict[str, float] | None = None) -> list[list[float]]:
    """Each key's pose with seeded noise; ``ramp`` moves a key's first control by that much per frame."""
    rng = np.random.default_rng(seed)
    out, since = [], 0
    for i, k in enumerate(keys):
        since = since + 1 if i and keys[i - 1] == k else 0
        pose = np.array(POSES[k]) + rng.uniform(-NOISE, NOISE, len(POSES[k]))
        if ramp and k in ramp:
            pose[0] += ramp[k] * since
        out.append(_r9s(np.clip(pose, 0, 1)))
    return out


def _case(name: str, keys: list[str], frames: list[int] | int = DEFAULT_TRANSITION_FRAMES, seed: int = 0, ramp: dict[str, float] | None = None) -> dict[str, Any]:
    targets = _targets(keys, seed, ramp)
    ns = frames if isinstance(frames, list) else [frames] * len(keys)
    # The closed loop: this frame's smoothing starts from the value shown the frame before.
    state, shown, smoothed = TransitionState(), None, []
    for k, t, n in zip(keys, targets, ns, strict=True):
        t_ = np.asarray(t)
        s = t_ if shown is None or shown.shape != t_.shape else shown + SMOOTHER_ALPHA * (t_ - shown)
        smoothed.append(_r9s(s))
        state, shown, _ = transition_step(state, k, t, smoothed[-1], n)
    controls, progress = run_transitions(keys, targets, smoothed, ns)
    inputs = [{"key": k, "target": t, "smoothed": s, "frames": n} for k, t, s, n in zip(keys, targets, smoothed, ns, strict=True)]
    expect: dict[str, Any] = {"controls": [_r9s(c) for c in controls], "progress": [r9(p) for p in progress]}
    if len({len(c) for c in controls}) == 1:
        j = jitter(controls, keys, DEFAULT_TRANSITION_FRAMES)
        expect["jitter"] = {"atRest": _maybe(j["at_rest"]), "acrossSwaps": _maybe(j["across_swaps"]), "peakAcrossSwaps": _maybe(j["peak_across_swaps"])}
    return {"name": name, "inputs": inputs, "expect": expect}


def _maybe(v: float | None) -> float | None:
    return None if v is None else r9(v)


SWAP = ["joy"] * 8 + ["surprise"] * 12
FLICKER = ["joy"] * 8 + ["surprise", "joy", "surprise", "joy"] + ["surprise"] * 12


def build_vectors() -> dict[str, Any]:
    cases = [
        _case("a swap", SWAP, seed=1),
        _case("a swap, transitions off (N = 0)", SWAP, 0, seed=1),
        _case("a swap in one frame (N = 1)", SWAP, 1, seed=1),
        _case("a swap during a transition restarts from the value shown", ["joy"] * 6 + ["surprise"] * 2 + ["anger"] * 10, seed=2),
        _case("a moving target is followed", ["joy"] * 6 + ["surprise"] * 10, seed=3, ramp={"surprise": 0.03}),
        _case("the first frame starts no transition; a change on the second does", ["surprise"] + ["joy"] * 8, seed=4),
        _case("another character's controls start afresh", ["joy"] * 5 + ["other:surprise"] * 5, seed=5),
        _case("turned off mid-transition: the smoothing at once", ["joy"] * 6 + ["surprise"] * 8, [5] * 8 + [0] * 6, seed=6),
        _case("a flickering swap", FLICKER, seed=7),
        _case("a flickering swap, transitions off (N = 0)", FLICKER, 0, seed=7),
    ]
    return {"format": FORMAT, "version": VERSION, "generator": GENERATOR, "tolerance": TOLERANCE, "smoother": {"alpha": SMOOTHER_ALPHA},
            "jitterWindow": DEFAULT_TRANSITION_FRAMES, "cases": cases}


def main(argv: list[str] | None = None) -> int:
    return vectors_main(argv, generator=GENERATOR, output=OUTPUT, build=build_vectors, description=__doc__.split("\n")[0])


if __name__ == "__main__":
    sys.exit(main())
