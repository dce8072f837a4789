"""Writes tests/vectors/canonical_recogniser.v1.json: the shared reference of the canonical
smoothing and the blend (web/src/canonical/recogniserParity.test.ts checks the TypeScript port).

Run ``python -m recognition.canonical.vectors`` from the repo root (``--check`` only compares).
Every input is rounded to 9 significant digits before it is used and every output when written,
so the file is a pure function of this module.

Layout: {format, version, generator, tolerance: {abs, rel}, labels: [CANONICAL_LABELS],
  names: [{label, canonical | null}],
  smoothing: [{name, description, frames: [[7 probabilities]], steps: [{posterior: [7], label}]}],
  blend: [{name, customLabels, customPosterior, canonicalPosterior, weight, threshold, posterior, label}]}.
Smoothing cases start from a fresh smoother; the blend's canonical labels are ``labels``.
Match: |actual − expected| ≤ abs + rel·|expected|; labels exactly.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..vectors_file import render, vectors_main
from .blend import blend_with_canonical
from .labels import CANONICAL_LABELS, canonical_name
from .smoothing import CANONICAL_HMM, initial_canonical_smoother, smooth_canonical

FORMAT = "mimic.canonical-recogniser-vectors"
VERSION = 1
GENERATOR = "python -m recognition.canonical.vectors"
OUTPUT = Path(__file__).resolve().parents[2] / "tests" / "vectors" / "canonical_recogniser.v1.json"
TOLERANCE = {"abs": 1e-9, "rel": 1e-7}
# Decisions (arg-max, threshold) must clear this gap so float noise in the port cannot flip them.
DECISION_GAP = 1e-6


def r9(v: float) -> float:
    """Round to 9 significant digits (the file's precision)."""
    return float(f"{v:.9g}")


def _simplex(x: np.ndarray) -> list[float]:
    return [r9(float(v)) for v in x / x.sum()]


def _network_sequence(rng: np.random.Generator, script: list[tuple[int, int]], sharp: float) -> list[list[float]]:
    """Per frame a noisy distribution peaked on the scripted label (index into CANONICAL_LABELS)."""
    frames = []
    for label, n in script:
        for _ in range(n):
            alpha = np.ones(len(CANONICAL_LABELS))
            alpha[label] += sharp
            frames.append(_simplex(rng.dirichlet(alpha)))
    return frames


def _check_decision(posterior: np.ndarray, thresholds: np.ndarray, case: str) -> None:
    order = np.argsort(-posterior, kind="stable")
    top = int(order[0])
    if posterior[top] - posterior[order[1]] < DECISION_GAP:
        raise AssertionError(f"{case}: near-tie in the posterior; change the case")
    if top != 0 and abs(posterior[top] - thresholds[top]) < DECISION_GAP:
        raise AssertionError(f"{case}: posterior within {DECISION_GAP} of its threshold; change the case")


def smoothing_steps(frames: list[list[float]], case: str) -> list[dict[str, Any]]:
    """Expected outputs of ``smooth_canonical`` from a fresh smoother."""
    s = initial_canonical_smoother()
    steps = []
    for p in frames:
        s, posterior, label = smooth_canonical(s, p)
        _check_decision(posterior, CANONICAL_HMM.thresholds, case)
        steps.append({"posterior": [r9(float(v)) for v in posterior], "label": label})
    return steps


def _smoothing_cases() -> list[dict[str, Any]]:
    rng = np.random.default_rng(5)
    idx = {lab: i for i, lab in enumerate(CANONICAL_LABELS)}
    script = [(idx["neutral"], 8), (idx["joy"], 12), (idx["neutral"], 6), (idx["surprise"], 10), (idx["anger"], 10), (idx["neutral"], 5)]
    noisy = _network_sequence(rng, script, sharp=6.0)
    spike = _network_sequence(rng, [(idx["neutral"], 5), (idx["fear"], 1), (idx["neutral"], 6)], sharp=30.0)
    # Exact zeros: the log is floored at 1e-9, so a zero is strong evidence against, not −∞.
    zeros = [[1.0, 0, 0, 0, 0, 0, 0]] * 3 + [[0, 0, 0, 0, 1.0, 0, 0]] * 6 + [[0, 0, 0, 0, 0, 0, 1.0]] * 4
    flat = [[r9(1 / 7)] * 7] * 4
    cases = [
        ("segments", "neutral, joy, neutral, surprise, anger (no neutral between), neutral; Dirichlet noise", noisy),
        ("one-frame-spike", "a single confident fear frame inside neutral is held off by the transition prior", spike),
        ("exact-zeros", "one-hot probabilities with exact zeros (the 1e-9 floor), joy then straight to surprise", zeros),
        ("uniform", "uniform probabilities: the prior alone decides", flat),
    ]
    return [{"name": n, "description": d, "frames": f, "steps": smoothing_steps(f, n)} for n, d, f in cases]


def _blend_case(name: str, custom_labels: list[str], custom: list[float], canonical: list[float], weight: float, threshold: float = 0.5) -> dict[str, Any]:
    custom = [r9(v) for v in custom]
    canonical = [r9(v) for v in canonical]
    posterior, label = blend_with_canonical(custom_labels, custom, CANONICAL_LABELS, canonical, weight, threshold)
    labels_idx = list(custom_labels)
    neutral = next((i for i, lab in enumerate(labels_idx) if canonical_name(lab) == "neutral"), -1)
    thresholds = np.full(len(labels_idx), threshold)
    if neutral >= 0:
        thresholds[neutral] = 0.0
    order = np.argsort(-posterior, kind="stable")
    if posterior[order[0]] - posterior[order[1]] < DECISION_GAP or (int(order[0]) != neutral and abs(posterior[order[0]] - threshold) < DECISION_GAP):
        raise AssertionError(f"{name}: near-tie or near-threshold; change the case")
    return {
        "name": name,
        "customLabels": custom_labels,
        "customPosterior": custom,
        "canonicalPosterior": canonical,
        "weight": weight,
        "threshold": threshold,
        "posterior": [r9(float(v)) for v in posterior],
        "label": label,
    }


def _blend_cases() -> list[dict[str, Any]]:
    seven = ["neutral", "anger", "disgust", "fear", "joy", "sadness", "surprise"]
    cal = ["neutral", "anger", "disgust", "fear", "joy", "sadness", "surprise"]
    rng = np.random.default_rng(9)
    # The set says joy, the network surprise: the weight decides which wins.
    a = _simplex(rng.dirichlet(np.ones(7)) * 0.3 + np.eye(7)[4] * 0.7)
    b = _simplex(rng.dirichlet(np.ones(7)) * 0.2 + np.eye(7)[6] * 0.8)
    return [
        _blend_case("calibrated-set", cal, a, b, 0.35),
        _blend_case("weight-0-is-the-set", cal, a, b, 0.0),
        _blend_case("weight-1-is-the-network", cal, a, b, 1.0),
        _blend_case("network-overrules", seven, [0.05, 0.02, 0.03, 0.05, 0.6, 0.05, 0.2], [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.94], 0.6),
        _blend_case("below-threshold-is-neutral", cal, [0.3, 0.05, 0.05, 0.05, 0.45, 0.05, 0.05], [0.3, 0.05, 0.05, 0.05, 0.45, 0.05, 0.05], 0.35),
        _blend_case("synonyms-and-a-custom-label", ["Neutral", "happy", "tongue out", "Surprised"], [0.1, 0.3, 0.45, 0.15],
                    [0.05, 0.01, 0.01, 0.01, 0.7, 0.02, 0.2], 0.5),
        _blend_case("zeros-are-floored", ["neutral", "joy", "sadness"], [0.0, 1.0, 0.0], [0.0, 0, 0, 0, 0.0, 1.0, 0], 0.35),
        _blend_case("no-neutral-in-the-set", ["joy", "surprise"], [0.4, 0.6], [0.2, 0.1, 0.1, 0.1, 0.3, 0.1, 0.1], 0.35, threshold=0.9),
        _blend_case("higher-threshold", cal, [0.1, 0.05, 0.05, 0.05, 0.6, 0.1, 0.05], [0.1, 0.05, 0.05, 0.05, 0.6, 0.1, 0.05], 0.35, threshold=0.7),
    ]


NAMES = ["neutral", "Happy", "  smile ", "mad", "Afraid", "scared", "disgusted", "Sad", "surprised", "JOY", "tongue out", "contempt", ""]


def build_vectors() -> dict[str, Any]:
    """The whole vectors document (deterministic)."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "generator": GENERATOR,
        "tolerance": TOLERANCE,
        "labels": list(CANONICAL_LABELS),
        "names": [{"label": n, "canonical": canonical_name(n)} for n in NAMES],
        "smoothing": _smoothing_cases(),
        "blend": _blend_cases(),
    }


def main(argv: list[str] | None = None) -> int:
    return vectors_main(argv, generator=GENERATOR, output=OUTPUT, build=build_vectors, description=__doc__.split("\n\n")[0])


if __name__ == "__main__":
    sys.exit(main())
