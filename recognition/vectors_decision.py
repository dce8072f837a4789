"""Writes tests/vectors/decision.v1.json: the shared reference of the expression decision
(recognition/classify/decision.py; web/src/classify/decision.test.ts checks the TypeScript port).

Run ``python -m recognition.vectors_decision`` from the repo root (``--check`` only compares).
Inputs are rounded to 9 significant digits before use and outputs when written, so the file is a
pure function of this module.

Layout: {format, version, generator, tolerance: {abs, rel}, canonicalLabels: [7],
  cases: [{name, description, settings: {blendCanonical, canonicalWeight, blendThreshold}, steps: [
     {event: "setRest" | "clearRest" | "forget"} |
     {event: "frame", face, recognition: {labels, posterior, label} | null, canonical: {posterior, label} | null,
      expect: {label, source, posterior: [..] | null, held}}]}]}.
Each case starts from a fresh state; the canonical answers' labels are ``canonicalLabels``.
Match: |actual − expected| ≤ abs + rel·|expected|; labels, sources and ``held`` exactly.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from .canonical.labels import CANONICAL_LABELS
from .vectors_file import render, vectors_main
from .classify.decision import (
    DecisionSettings,
    DecisionState,
    RecogniserAnswer,
    decide_expression,
    forget_last_expression,
    with_rest_pose,
    without_rest_pose,
)

FORMAT = "mimic.decision-vectors"
VERSION = 1
GENERATOR = "python -m recognition.vectors_decision"
OUTPUT = Path(__file__).resolve().parent.parent / "tests" / "vectors" / "decision.v1.json"
TOLERANCE = {"abs": 1e-9, "rel": 1e-7}
# A blended arg-max or threshold test must clear this gap so float noise in the port cannot flip it.
DECISION_GAP = 1e-6

EVENTS = {"setRest": with_rest_pose, "clearRest": without_rest_pose, "forget": forget_last_expression}


def r9(v: float) -> float:
    return float(f"{v:.9g}")


def _peaked(rng: np.random.Generator, n: int, top: int, sharp: float) -> list[float]:
    alpha = np.ones(n)
    alpha[top] += sharp
    p = rng.dirichlet(alpha)
    return [r9(float(v)) for v in p / p.sum()]


class _Case:
    """Builds one case's steps, computing each expectation with the reference as it goes."""

    def __init__(self, name: str, description: str, settings: DecisionSettings, custom_labels: list[str], seed: int):
        self.name, self.description, self.settings = name, description, settings
        self.custom_labels = custom_labels
        self.rng = np.random.default_rng(seed)
        self.state = DecisionState()
        self.steps: list[dict[str, Any]] = []

    def event(self, name: str) -> None:
        self.state = EVENTS[name](self.state)
        self.steps.append({"event": name})

    def frame(self, face: bool = True, custom: str | None = None, canonical: str | None = None, sharp: float = 6.0) -> None:
        rec = can = None
        rec_doc = can_doc = None
        if custom is not None:
            p = _peaked(self.rng, len(self.custom_labels), self.custom_labels.index(custom), sharp)
            # The set's own thresholded label: the arg-max if it clears 0.5, else its neutral.
            top = int(np.argmax(p))
            label = self.custom_labels[top] if p[top] > 0.5 else self.custom_labels[0]
            rec = RecogniserAnswer.of(self.custom_labels, p, label)
            rec_doc = {"labels": self.custom_labels, "posterior": p, "label": label}
        if canonical is not None:
            p = _peaked(self.rng, len(CANONICAL_LABELS), CANONICAL_LABELS.index(canonical), sharp)
            top = int(np.argmax(p))
            label = CANONICAL_LABELS[top] if p[top] > 0.5 else "neutral"
            can = RecogniserAnswer.of(CANONICAL_LABELS, p, label)
            can_doc = {"posterior": p, "label": label}
        self.state, e = decide_expression(self.state, face, rec, can, self.settings)
        if e.source == "blend":
            self._check_gap(e.posterior)
        self.steps.append({
            "event": "frame", "face": face, "recognition": rec_doc, "canonical": can_doc,
            "expect": {"label": e.label, "source": e.source,
                       "posterior": None if e.posterior is None else [r9(float(v)) for v in e.posterior], "held": e.held},
        })

    def _check_gap(self, posterior: np.ndarray) -> None:
        order = np.argsort(-posterior, kind="stable")
        if posterior[order[0]] - posterior[order[1]] < DECISION_GAP or abs(posterior[order[0]] - self.settings.blend_threshold) < DECISION_GAP:
            raise AssertionError(f"{self.name}: near-tie or near-threshold blend; change the case")

    def doc(self) -> dict[str, Any]:
        s = self.settings
        return {"name": self.name, "description": self.description,
                "settings": {"blendCanonical": s.blend_canonical, "canonicalWeight": s.canonical_weight, "blendThreshold": s.blend_threshold},
                "steps": self.steps}


def _cases() -> list[dict[str, Any]]:
    custom = ["neutral", "smile", "jaw_open", "brows_up"]
    calibration = list(CANONICAL_LABELS)
    out = []

    c = _Case("custom-set", "a custom set alone: its labels; no face is none; a face it cannot decide holds the last label",
              DecisionSettings(), custom, 1)
    for lab in ["neutral"] * 3 + ["smile"] * 4:
        c.frame(custom=lab)
    c.frame(custom=None)  # features failed on this face: smile holds
    c.frame(custom=None)
    c.frame(face=False)
    c.frame(custom=None)  # nothing to hold after the face was lost
    for lab in ["jaw_open"] * 3 + ["brows_up"] * 2:
        c.frame(custom=lab)
    c.event("forget")
    c.frame(custom=None)
    out.append(c.doc())

    c = _Case("calibration-blend", "a calibration set blended with the network at 0.35; frames the network did not answer use the set alone",
              DecisionSettings(blend_canonical=True), calibration, 2)
    for lab, net in [("neutral", "neutral"), ("joy", "joy"), ("joy", "surprise"), ("surprise", "surprise"), ("anger", None),
                     ("anger", "anger"), ("sadness", "neutral"), ("neutral", "sadness"), ("fear", "fear"), ("disgust", "anger")]:
        c.frame(custom=lab, canonical=net, sharp=4.0)
    c.frame(custom=None, canonical="joy")  # the set's input is not there: the blend holds
    c.frame(face=False, canonical=None)
    out.append(c.doc())

    c = _Case("blend-weight-and-threshold", "the network weighs 0.8 and a blended label must clear 0.7",
              DecisionSettings(blend_canonical=True, canonical_weight=0.8, blend_threshold=0.7), calibration, 3)
    for lab, net in [("joy", "surprise"), ("joy", "joy"), ("surprise", "joy"), ("neutral", "fear"), ("sadness", "sadness")]:
        c.frame(custom=lab, canonical=net, sharp=8.0)
    out.append(c.doc())

    c = _Case("canonical-rest-pose", "the network alone: a face that shows joy at rest; after Set rest pose joy counts as neutral until cleared",
              DecisionSettings(), custom, 4)
    for net in ["joy", "joy", "surprise", "joy"]:
        c.frame(canonical=net, sharp=20.0)
    c.event("setRest")
    for net in ["joy", "surprise", "joy", "anger"]:
        c.frame(canonical=net, sharp=20.0)
    c.frame(face=False)
    c.frame(canonical="joy", sharp=20.0)
    c.event("clearRest")
    c.frame(canonical="joy", sharp=20.0)
    c.frame(face=False)
    c.event("setRest")  # the last frame had no face: nothing becomes neutral
    c.frame(canonical="joy", sharp=20.0)
    out.append(c.doc())

    c = _Case("network-until-the-set-decides", "a set whose cnn input lags: the network shows until the set decides, then the set holds",
              DecisionSettings(), custom, 5)
    c.frame(custom=None, canonical="joy", sharp=20.0)
    c.frame(custom=None, canonical="joy", sharp=20.0)
    c.frame(custom="smile", canonical="joy")
    c.frame(custom=None, canonical="surprise", sharp=20.0)
    c.frame(custom="jaw_open", canonical="surprise")
    c.event("forget")
    c.frame(custom=None, canonical="surprise", sharp=20.0)
    c.frame(custom=None, canonical=None)
    out.append(c.doc())
    return out


def build_vectors() -> dict[str, Any]:
    return {"format": FORMAT, "version": VERSION, "generator": GENERATOR, "tolerance": TOLERANCE,
            "canonicalLabels": list(CANONICAL_LABELS), "cases": _cases()}


def main(argv: list[str] | None = None) -> int:
    return vectors_main(argv, generator=GENERATOR, output=OUTPUT, build=build_vectors, description=__doc__.split("\n\n")[0])


if __name__ == "__main__":
    sys.exit(main())
