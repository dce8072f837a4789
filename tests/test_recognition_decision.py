"""The expression decision (recognition.classify.decision), the reference of web/src/classify/decision.ts:
its vectors are what the generator writes, and the behaviours a performer notices hold."""

from __future__ import annotations

import numpy as np

from recognition import vectors_decision
from recognition.canonical.labels import CANONICAL_LABELS
from recognition.classify.decision import (
    DecisionSettings,
    DecisionState,
    RecogniserAnswer,
    decide_expression,
    forget_last_expression,
    with_rest_pose,
    without_rest_pose,
)


def _canonical(label: str) -> RecogniserAnswer:
    return RecogniserAnswer.of(CANONICAL_LABELS, [0.94 if lab == label else 0.01 for lab in CANONICAL_LABELS], label)


def _custom(label: str, labels=("neutral", "smile", "jaw_open")) -> RecogniserAnswer:
    return RecogniserAnswer.of(labels, [0.8 if lab == label else 0.2 / (len(labels) - 1) for lab in labels], label)


def test_vectors_file_is_what_the_generator_writes() -> None:
    committed = vectors_decision.OUTPUT.read_text()
    assert committed == vectors_decision.render(vectors_decision.build_vectors()), (
        "tests/vectors/decision.v1.json differs from a regeneration: run python -m recognition.vectors_decision")


def test_vectors_cover_every_source_and_event() -> None:
    doc = vectors_decision.build_vectors()
    steps = [s for c in doc["cases"] for s in c["steps"]]
    assert {s["expect"]["source"] for s in steps if s["event"] == "frame"} == {"custom", "blend", "canonical", "none"}
    assert {s["event"] for s in steps} == {"frame", "setRest", "clearRest", "forget"}
    assert any(s["event"] == "frame" and s["expect"]["held"] for s in steps)


def test_the_rest_pose_label_counts_as_neutral_until_cleared() -> None:
    s, e = decide_expression(DecisionState(), True, None, _canonical("joy"))
    assert (e.label, e.source) == ("joy", "canonical")
    s = with_rest_pose(s)
    s, e = decide_expression(s, True, None, _canonical("joy"))
    assert e.label == "neutral"
    s, e = decide_expression(s, True, None, _canonical("surprise"))
    assert e.label == "surprise"
    _, e = decide_expression(without_rest_pose(s), True, None, _canonical("joy"))
    assert e.label == "joy"


def test_a_set_wins_over_the_network_and_blends_only_as_a_calibration_set() -> None:
    labels = tuple("smile" if lab == "joy" else lab for lab in CANONICAL_LABELS)
    rc = _custom("smile", labels)
    _, alone = decide_expression(DecisionState(), True, rc, _canonical("surprise"))
    assert (alone.label, alone.source) == ("smile", "custom")
    _, blended = decide_expression(DecisionState(), True, rc, _canonical("surprise"), DecisionSettings(blend_canonical=True, canonical_weight=0.9))
    assert (blended.label, blended.source) == ("surprise", "blend")
    assert np.isclose(blended.posterior.sum(), 1.0)


def test_a_face_the_set_cannot_decide_holds_its_label_and_no_face_shows_nothing() -> None:
    s, _ = decide_expression(DecisionState(), True, _custom("jaw_open"), None)
    s, e = decide_expression(s, True, None, _canonical("joy"))
    assert (e.label, e.source, e.held) == ("jaw_open", "custom", True)
    s, e = decide_expression(s, False, None, None)
    assert (e.label, e.source) == ("neutral", "none")
    _, e = decide_expression(forget_last_expression(s), True, None, _canonical("joy"))
    assert e.source == "canonical"
