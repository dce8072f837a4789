"""CLASSIFY + SMOOTH (recognition.classify): eq. 11 ensembles, eq. 12–13 decay, eq. 14 HMM, fitting,
model JSON, and the shared vectors in tests/vectors/classify.v1.json."""

from __future__ import annotations

import copy
import json
import math
from dataclasses import replace

import numpy as np
import pytest

from recognition.classify import (
    HmmConfig,
    LabelledRecording,
    ModelFormatError,
    ScoredSequence,
    SvmConfig,
    TrainConfig,
    TransitionParams,
    batched_decode,
    decay_weights,
    decode_sequences,
    ensemble_step,
    fit_transition_params,
    hmm_step,
    initial_ensemble_state,
    initial_hmm_state,
    initial_recognizer_state,
    interval_f1,
    model_from_json,
    model_to_json,
    objective_scores,
    pile_count,
    recognize_step,
    score_ensembles,
    svm_input,
    train_expression_model,
    train_linear_svms,
    transition_matrix,
)
from recognition.classify.synthetic import cluster_centres, demonstrations, performance
from recognition.vectors_classify import GENERATOR, OUTPUT, build_vectors, render

LABELS5 = ("neutral", "a", "b", "c", "d")
FAST = TrainConfig(seed=3, repeats=2, cv_folds=0)


@pytest.fixture(scope="module")
def clusters():
    centres = cluster_centres(5, 20, seed=5, separation=2.5)
    recs = demonstrations(centres, LABELS5, frames=30, noise=1.0, seed=6)
    return centres, recs


@pytest.fixture(scope="module")
def model5(clusters):
    return train_expression_model(clusters[1], feature_schema="test-20", config=FAST)


# --- eq. 11: ensembles ---------------------------------------------------------------------------


def test_pile_count_rounds_ratio_and_is_at_least_one():
    assert pile_count(45, 450) == 10
    assert pile_count(20, 30) == 2  # 1.5 rounds half up
    assert pile_count(50, 10) == 1  # fewer negatives than positives: one pile of all of them
    with pytest.raises(ValueError):
        pile_count(0, 10)


def test_ensemble_has_tN_svms_with_uniform_weights(model5):
    # 30 positives vs 120 negatives → N = 4 piles, t = 2 repeats → 8 SVMs of weight 1/8 per label.
    assert list(np.diff(model5.svm_start)) == [8] * 5
    np.testing.assert_allclose(model5.initial_weights, 1 / 8)


def test_ensemble_separates_held_out_clusters(clusters, model5):
    centres, _ = clusters
    x, truth = performance(centres, [(i % 5, 12) for i in range(15)], noise=1.0, seed=99)
    state = initial_ensemble_state(model5)
    hits = 0
    for xi, ti in zip(x, truth):
        state, scores = ensemble_step(model5, state, xi)
        hits += int(np.argmax(scores) == ti)
    assert hits / len(truth) >= 0.95


def test_training_is_deterministic_for_a_seed(clusters):
    a = train_expression_model(clusters[1], feature_schema="s", config=FAST)
    b = train_expression_model(clusters[1], feature_schema="s", config=FAST)
    c = train_expression_model(clusters[1], feature_schema="s", config=replace(FAST, seed=4))
    assert np.array_equal(a.svm_w, b.svm_w) and np.array_equal(a.svm_b, b.svm_b)
    assert not np.array_equal(a.svm_w, c.svm_w)  # a different seed gives different piles


def test_svm_solver_separates_a_linear_problem():
    rng = np.random.default_rng(0)
    x = rng.normal(size=(80, 5))
    y = np.where(x @ np.array([1.0, -2.0, 0.5, 0.0, 0.0]) + 0.3 > 0, 1.0, -1.0)
    w, b = train_linear_svms(x, np.full((80, 1), 1 / 80), y[:, None], SvmConfig(lam=0.01, iterations=300))
    assert np.mean(np.sign(x @ w[0] + b[0]) == y) >= 0.97


def test_constant_feature_gets_unit_std(clusters):
    recs = [LabelledRecording(np.hstack([r.features, np.ones((len(r.labels), 1))]), r.labels) for r in clusters[1]]
    m = train_expression_model(recs, feature_schema="s", config=FAST)
    assert m.std[-1] == 1.0 and np.all(np.isfinite(m.svm_w))


# --- eq. 12–13: online re-weighting ----------------------------------------------------------------


def test_decay_lowers_conflicting_weights_and_keeps_unit_sum(model5, clusters):
    m = replace(model5, beta=0.1)
    x = clusters[0][2] + 0.5  # near label "b"
    state = initial_ensemble_state(m)
    before = state.weights.copy()
    scores, margins = score_ensembles(m, state, x)
    new = decay_weights(m, state, margins, scores)
    assert np.array_equal(state.weights, before)  # pure: input untouched
    conflict = (margins > 0) != (scores[m.svm_owner] > 0)
    for li in range(m.n_labels):
        sl = slice(m.svm_start[li], m.svm_start[li + 1])
        assert math.isclose(new.weights[sl].sum(), 1.0, rel_tol=1e-12)
        c = conflict[sl]
        if c.any() and (~c).any():
            assert np.all(new.weights[sl][c] < before[sl][c])
            assert np.all(new.weights[sl][~c] > before[sl][~c])
        else:  # all agree (or all conflict): renormalisation restores the same weights
            np.testing.assert_allclose(new.weights[sl], before[sl])


def test_decay_handcrafted_zero_margin_counts_as_negative():
    data = _tiny_model_json()
    data["beta"] = 0.5
    m = model_from_json(data)
    state = initial_ensemble_state(m)
    # a's SVMs: margins (1, 0) → F = 0.5 > 0; the zero margin is a negative decision → it decays.
    state, scores = ensemble_step(m, state, np.array([1.0, 0.0]))
    a = state.weights[m.svm_start[1] : m.svm_start[2]]
    np.testing.assert_allclose(a, [0.5 / 0.75, 0.25 / 0.75])


def test_beta_zero_keeps_weights(model5, clusters):
    m = replace(model5, beta=0.0)
    state = initial_ensemble_state(m)
    for x in clusters[1][1].features[:5]:
        state, _ = ensemble_step(m, state, x)
    np.testing.assert_allclose(state.weights, m.initial_weights)


# --- eq. 14: HMM -------------------------------------------------------------------------------------


@pytest.mark.parametrize("n_labels", [2, 3, 5, 11])
def test_transition_rows_sum_to_one_for_random_params(n_labels):
    rng = np.random.default_rng(n_labels)
    for _ in range(50):
        p = TransitionParams.from_tuple(rng.uniform(0, 1, size=4) * rng.choice([1e-3, 1, 10], size=4))
        a = transition_matrix(p, n_labels)
        np.testing.assert_allclose(a.sum(axis=1), 1.0, rtol=1e-12)
        assert np.all(a >= 0)
        idx = np.arange(1, n_labels)
        np.testing.assert_array_equal(a[idx, idx], a[idx, 0])  # expression self = → neutral
        assert np.all(a[0, 1:] == a[0, 1])  # neutral → each expression equal


def test_transition_rejects_bad_params():
    for p in [(-0.1, 1, 1, 0), (math.nan, 1, 1, 0), (0, 0, 1, 0), (1, 1, 0, 0)]:
        with pytest.raises(ValueError):
            transition_matrix(TransitionParams.from_tuple(p), 4)
    # With a single expression the switch weight has no entry, so stay = 0 leaves a zero row.
    with pytest.raises(ValueError):
        transition_matrix(TransitionParams(1, 1, 0, 1), 2)


def _hmm(params=TransitionParams(), n_labels=4, threshold=0.5, temperature=0.5):
    th = np.full(n_labels, threshold)
    th[0] = 0
    cfg = HmmConfig(params, th, temperature)
    return cfg, transition_matrix(params, n_labels)


def _scores_for(label, n_labels=4, high=1.0, low=-1.0):
    s = np.full(n_labels, low)
    s[label] = high
    return s


def _run(cfg, a, seq):
    state = initial_hmm_state(cfg.thresholds.size)
    out = []
    for s in seq:
        state, lab = hmm_step(cfg, a, state, s)
        out.append(lab)
    return out


def test_hmm_suppresses_single_frame_flicker():
    cfg, a = _hmm()
    seq = [_scores_for(0)] * 10 + [_scores_for(2)] + [_scores_for(0)] * 10
    assert _run(cfg, a, seq) == [0] * 21


def test_hmm_switches_within_a_few_frames_on_a_sustained_change_and_back():
    cfg, a = _hmm()
    seq = [_scores_for(0)] * 10 + [_scores_for(2)] * 10 + [_scores_for(0)] * 10
    labels = _run(cfg, a, seq)
    first = labels.index(2)
    assert 10 < first <= 13 and all(x == 2 for x in labels[first:20])
    assert all(x == 0 for x in labels[23:])


def test_hmm_threshold_falls_back_to_neutral():
    cfg, a = _hmm(threshold=0.999)
    labels = _run(cfg, a, [_scores_for(1, high=0.2, low=0.0)] * 20)
    assert labels == [0] * 20


def test_hmm_posterior_is_normalised_and_input_untouched():
    cfg, a = _hmm()
    state = initial_hmm_state(4)
    before = state.posterior.copy()
    new, _ = hmm_step(cfg, a, state, np.array([3.0, -2.0, 100.0, -50.0]))
    assert np.array_equal(state.posterior, before)
    assert math.isclose(new.posterior.sum(), 1.0) and np.all(np.isfinite(new.posterior))


def test_hmm_recovers_when_every_state_underflows():
    # neutral → expressions 0 and a temperature so small that neutral's emission underflows.
    cfg, a = _hmm(params=TransitionParams(1.0, 0.0, 1.0, 0.0), temperature=1e-3)
    state, lab = hmm_step(cfg, a, initial_hmm_state(4), np.array([-10.0, 5.0, -10.0, -10.0]))
    assert lab == 1 and np.all(np.isfinite(state.posterior))


# --- fitting ------------------------------------------------------------------------------------------


def _flicker_sequences(seed=0, n=4):
    """Ensemble-like scores whose per-frame argmax flickers ~15 % of the time."""
    rng = np.random.default_rng(seed)
    seqs = []
    for _ in range(n):
        truth = np.concatenate([np.full(15, 0), np.full(12, 1), np.full(15, 0), np.full(12, 2), np.full(10, 0)])
        scores = -np.ones((truth.size, 3))
        scores[np.arange(truth.size), truth] = 1.0
        flick = rng.random(truth.size) < 0.15
        scores[flick, rng.integers(1, 3, size=flick.sum())] = 2.5
        scores += 0.2 * rng.normal(size=scores.shape)
        seqs.append(ScoredSequence(scores, truth))
    return seqs


@pytest.mark.parametrize("objective", ["interval_f1", "frame_accuracy"])
def test_fitting_improves_cv_score_over_the_default(objective):
    seqs = _flicker_sequences()
    th = np.array([0.0, 0.5, 0.5])
    start = TransitionParams(0.5, 1.0, 1.0, 1.0)  # next to no smoothing: every flicker passes
    params, best, base = fit_transition_params(seqs, th, 0.5, start=start, objective=objective)
    assert best > base
    held = _flicker_sequences(seed=1)  # and it generalises to fresh sequences
    fitted = objective_scores([params, start], held, th, 0.5, objective)
    assert fitted[0] > fitted[1]


def test_batched_decode_matches_reference_hmm_step():
    seqs = _flicker_sequences(n=2)
    th = np.array([0.0, 0.5, 0.5])
    cands = [TransitionParams(), TransitionParams(0.5, 1, 1, 1), TransitionParams(0.99, 0.001, 1, 0.01)]
    decoded, valid = batched_decode(cands, seqs, th, 0.5)
    assert valid.all()
    for gi, p in enumerate(cands):
        ref = decode_sequences(seqs, HmmConfig(p, th, 0.5))
        for d, r in zip(decoded, ref):
            assert np.array_equal(d[gi], r)


def test_interval_f1_counts_flicker_as_false_positive():
    truth = np.array([0, 0, 1, 1, 1, 0, 0, 2, 2, 0])
    assert interval_f1(truth, truth) == (2, 2, 2)
    flick = truth.copy()
    flick[0] = 2
    flick[3] = 0  # also split the first interval in two
    assert interval_f1(flick, truth) == (2, 4, 2)


def test_end_to_end_training_records_cv_and_runs(clusters):
    cfg = TrainConfig(seed=1, repeats=2, cv_folds=3, sweeps=2)
    m = train_expression_model(clusters[1], feature_schema="test-20", config=cfg)
    tw = m.trained_with
    assert tw["cvScore"] >= tw["cvScoreAtStart"] and tw["framesPerLabel"]["a"] == 30
    assert m.labels == LABELS5
    state = initial_recognizer_state(m)
    x, _ = performance(clusters[0], [(0, 5), (3, 10)], noise=1.0, seed=5)
    outs = []
    for xi in x:
        state, out = recognize_step(m, state, xi)
        outs.append(out.label)
    assert outs[:3] == ["neutral"] * 3 and outs[-5:] == ["c"] * 5


def test_training_input_errors(clusters):
    with pytest.raises(ValueError, match="neutral"):
        train_expression_model(clusters[1][1:], feature_schema="s", config=FAST)
    with pytest.raises(ValueError, match="besides neutral"):
        train_expression_model(clusters[1][:1], feature_schema="s", config=FAST)
    bad = clusters[1][1].features.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        train_expression_model([clusters[1][0], LabelledRecording(bad, clusters[1][1].labels)], feature_schema="s", config=FAST)


# --- feature validation at inference ---------------------------------------------------------------


def test_recognize_step_rejects_nan_and_wrong_length(model5):
    state = initial_recognizer_state(model5)
    x = np.zeros(model5.n_features)
    x[3] = np.nan
    with pytest.raises(ValueError, match="non-finite values at index 3"):
        recognize_step(model5, state, x)
    with pytest.raises(ValueError, match="length"):
        recognize_step(model5, state, np.zeros(model5.n_features + 1))


# --- model JSON ------------------------------------------------------------------------------------


def _tiny_model_json():
    return {
        "format": "mimic.expression-model",
        "version": 1,
        "labels": ["neutral", "a"],
        "featureSchema": 7,
        "featureCount": 2,
        "standardisation": {"mean": [0.0, 0.0], "std": [1.0, 1.0]},
        "ensembles": {
            "neutral": {"svms": [{"w": [-1.0, 0.0], "b": 0.0}], "weights": [1.0]},
            "a": {"svms": [{"w": [1.0, 0.0], "b": 0.0}, {"w": [0.0, 1.0], "b": 0.0}], "weights": [0.5, 0.5]},
        },
        "hmm": {
            "params": {"neutralStay": 0.9, "neutralLeave": 0.1, "expressionStay": 1.0, "expressionSwitch": 0.0},
            "thresholds": {"a": 0.5},
            "temperature": 1.0,
        },
        "beta": 0.01,
        "trainedWith": {},
    }


def test_model_json_round_trip_is_exact(model5, clusters):
    text = json.dumps(model_to_json(model5))
    back = model_from_json(json.loads(text))
    for f in ("mean", "std", "svm_w", "svm_b", "svm_start", "initial_weights"):
        assert np.array_equal(getattr(back, f), getattr(model5, f)), f
    assert back.hmm.params == model5.hmm.params and back.labels == model5.labels
    sa, sb = initial_recognizer_state(model5), initial_recognizer_state(back)
    for x in clusters[1][2].features[:5]:
        sa, oa = recognize_step(model5, sa, x)
        sb, ob = recognize_step(back, sb, x)
        assert np.array_equal(oa.posterior, ob.posterior)


def _mutate(path, value):
    data = _tiny_model_json()
    node = data
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return data


_DELETE = object()


@pytest.mark.parametrize(
    "path,value,message",
    [
        (("format",), "other", "format must be"),
        (("version",), 2, "unsupported version 2"),
        (("labels",), ["neutral"], "labels must be"),
        (("labels",), ["neutral", "neutral"], "labels must be"),
        (("featureCount",), 3, "standardisation.mean must be an array of 3"),
        (("standardisation", "std"), [1.0, 0.0], "std must be > 0"),
        (("ensembles", "a", "svms", 0, "w"), [1.0], r"ensembles\['a'\].svms\[0\].w must be an array of 2"),
        (("ensembles", "a", "svms", 1, "b"), math.nan, r"ensembles\['a'\].svms\[1\].b must be a finite number"),
        (("ensembles", "a", "weights"), [1.0], r"ensembles\['a'\].weights must be an array of 2"),
        (("ensembles", "a"), _DELETE, r"ensembles\['a'\] must be an object"),
        (("hmm", "thresholds"), {}, r"hmm.thresholds\['a'\] must be a finite number"),
        (("hmm", "temperature"), 0.0, "temperature must be > 0"),
        (("hmm", "params", "neutralStay"), -1.0, "hmm.params"),
        (("beta",), 1.0, "beta must be in"),
    ],
)
def test_model_json_validation_errors(path, value, message):
    with pytest.raises(ModelFormatError, match=message):
        model_from_json(_mutate(path, value))


# --- shared vectors --------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def vectors():
    return json.loads(OUTPUT.read_text())


def test_vectors_file_is_current_and_compact():
    text = render(build_vectors())
    assert OUTPUT.read_text() == text, f"tests/vectors/classify.v1.json is stale: run `{GENERATOR}`"
    assert len(text) < 1_000_000


def test_vectors_header(vectors):
    assert vectors["format"] == "mimic.classify-vectors" and vectors["version"] == 1
    assert vectors["generator"] == GENERATOR and set(vectors["tolerance"]) == {"abs", "rel"}
    names = {c["name"] for c in vectors["cases"]}
    assert {"clustered-sequence", "all-zero-features", "nan-feature", "single-expression", "ties"} <= names


def _close(actual, expected, tol, where):
    a, e = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    bad = np.abs(a - e) > tol["abs"] + tol["rel"] * np.abs(e)
    assert not bad.any(), f"{where}: {a[bad]} != {e[bad]} (regenerate with `{GENERATOR}` if intended)"


def test_python_matches_vectors_step_by_step(vectors):
    tol = vectors["tolerance"]
    for case in vectors["cases"]:
        model = model_from_json(copy.deepcopy(vectors["models"][case["model"]]))
        state = initial_recognizer_state(model)
        for i, (frame, exp) in enumerate(zip(case["frames"], case["steps"])):
            x = np.array([math.nan if v is None else v for v in frame])
            where = f"{case['name']} step {i}"
            if "error" in exp:
                with pytest.raises(ValueError, match=exp["error"]):
                    recognize_step(model, state, x)
                continue
            state, out = recognize_step(model, state, x)
            _close(out.scores, exp["scores"], tol, where + " scores")
            _close(out.posterior, exp["posterior"], tol, where + " posterior")
            for li, lab in enumerate(model.labels):
                sl = slice(model.svm_start[li], model.svm_start[li + 1])
                _close(state.ensemble.weights[sl], exp["weights"][lab], tol, f"{where} weights[{lab}]")
            assert out.label == exp["label"], where


def test_vectors_cover_flicker_suppression_and_ties(vectors):
    cases = {c["name"]: c for c in vectors["cases"]}
    seq = [s["label"] for s in cases["clustered-sequence"]["steps"]]
    assert seq[6] == "neutral"  # the 1-frame mouth_left spike is smoothed away
    ties = cases["ties"]["steps"]
    assert ties[0]["posterior"][1] == ties[0]["posterior"][2] and ties[0]["label"] == "a"


# --- input transform (region selection + PCA), CV confusion, progress ------------------------------

APPEARANCE_SCHEMA = "v1:eq5+hog"  # 10 + 4356 values: the hog block's 225 regions are selectable


@pytest.fixture(scope="module")
def appearance():
    """Neutral + 3 expressions on the eq5+hog layout; only 20 hog regions (and eq5) carry the label."""
    from recognition.classify.train import _region_groups, feature_layout

    labels = ("neutral", "a", "b", "c")
    layout = feature_layout(APPEARANCE_SCHEMA, 4366)
    groups, _ = _region_groups(layout)
    informative = np.concatenate([np.arange(10)] + [groups[j] for j in range(0, 225, 11)])
    centres = np.zeros((4, 4366))
    centres[:, informative] = cluster_centres(4, informative.size, seed=41, separation=2.0)
    recs = demonstrations(centres, labels, frames=24, noise=1.0, seed=42)
    return centres, recs, informative


@pytest.fixture(scope="module")
def appearance_model(appearance):
    cfg = TrainConfig(seed=4, repeats=2, cv_folds=2, sweeps=1)
    return train_expression_model(appearance[1], feature_schema=APPEARANCE_SCHEMA, config=cfg)


def test_appearance_model_selects_regions_and_projects(appearance_model, appearance):
    t = appearance_model.transform
    assert t is not None and t.feature_count == 4366
    assert t.selected is not None and np.all(np.diff(t.selected) > 0)
    assert set(range(10)) <= set(t.selected.tolist())  # geometric values are always kept
    assert t.n_selected < 4366 and t.components is not None
    assert t.n_outputs <= 64 and appearance_model.svm_w.shape[1] == t.n_outputs
    assert appearance_model.mean.shape == (t.n_selected,)
    regions = appearance_model.trained_with["selectedRegions"]["hog"]
    kept_informative = len(set(regions) & set(range(0, 225, 11)))
    assert kept_informative >= 15, regions  # the informative regions are found
    assert appearance_model.trained_with["pcaComponents"] == t.n_outputs


def test_appearance_model_recognises_a_performance(appearance_model, appearance):
    segments = [(0, 6), (1, 10), (0, 6), (3, 10), (0, 6), (2, 10)]
    x, truth = performance(appearance[0], segments, noise=1.0, seed=43)
    state = initial_recognizer_state(appearance_model)
    got = []
    for xi in x:
        state, out = recognize_step(appearance_model, state, xi)
        got.append(out.label_index)
    got = np.array(got)
    assert np.mean(got == truth) >= 0.75
    ends = np.cumsum([n for _, n in segments])
    for (label, _), end in zip(segments, ends):  # settled by the end of every segment
        assert got[end - 3 : end].tolist() == [label] * 3


def test_narrow_models_have_no_transform_and_keep_the_v1_layout(model5):
    assert model5.transform is None
    data = model_to_json(model5)
    assert "inputTransform" not in data and data["version"] == 1
    assert len(data["standardisation"]["mean"]) == data["featureCount"] == 20
    # A schema-validated document may spell "absent" as null.
    assert model_from_json({**data, "inputTransform": None}).transform is None


def test_transform_round_trips_through_json(appearance_model):
    data = json.loads(json.dumps(model_to_json(appearance_model)))
    assert set(data["inputTransform"]) == {"selectedIndices", "projection"}
    back = model_from_json(data)
    ta, tb = appearance_model.transform, back.transform
    assert tb.feature_count == ta.feature_count
    assert np.array_equal(tb.selected, ta.selected)
    assert np.array_equal(tb.projection_mean, ta.projection_mean)
    assert np.array_equal(tb.components, ta.components)
    assert json.dumps(model_to_json(back)["inputTransform"]) == json.dumps(data["inputTransform"])


def test_transform_model_predicts_identically_after_a_json_round_trip(appearance_model, appearance):
    back = model_from_json(json.loads(json.dumps(model_to_json(appearance_model))))
    assert np.array_equal(svm_input(back, appearance[1][1].features), svm_input(appearance_model, appearance[1][1].features))
    x, _ = performance(appearance[0], [(0, 4), (2, 8), (0, 4), (1, 8)], noise=1.0, seed=44)
    sa, sb = initial_recognizer_state(appearance_model), initial_recognizer_state(back)
    for xi in x:
        sa, oa = recognize_step(appearance_model, sa, xi)
        sb, ob = recognize_step(back, sb, xi)
        # Weights of 1/(tN) are renormalised on load (w / sum w), which can move them by an ulp.
        np.testing.assert_allclose(ob.scores, oa.scores, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(ob.posterior, oa.posterior, rtol=1e-12, atol=1e-14)
        assert oa.label == ob.label


def test_transform_inference_rejects_nan_at_an_unselected_index(appearance_model):
    t = appearance_model.transform
    unselected = int(np.setdiff1d(np.arange(t.feature_count), t.selected)[0])
    x = np.zeros(t.feature_count)
    x[unselected] = np.nan
    with pytest.raises(ValueError, match=f"non-finite values at index {unselected}"):
        recognize_step(appearance_model, initial_recognizer_state(appearance_model), x)


def test_transform_model_file_rejects_bad_transforms(appearance_model):
    data = model_to_json(appearance_model)
    bad = copy.deepcopy(data)
    bad["inputTransform"]["selectedIndices"][1] = bad["inputTransform"]["selectedIndices"][0]
    with pytest.raises(ModelFormatError, match=r"selectedIndices\[1\]"):
        model_from_json(bad)
    bad = copy.deepcopy(data)
    bad["inputTransform"]["projection"]["components"][0] = [0.0]
    with pytest.raises(ModelFormatError, match=r"components\[0\] must be an array"):
        model_from_json(bad)


def test_training_with_a_transform_is_deterministic_for_a_seed(appearance):
    cfg = TrainConfig(seed=9, repeats=1, cv_folds=2, sweeps=1)
    a = train_expression_model(appearance[1], feature_schema=APPEARANCE_SCHEMA, config=cfg)
    b = train_expression_model(appearance[1], feature_schema=APPEARANCE_SCHEMA, config=cfg)
    assert json.dumps(model_to_json(a)) == json.dumps(model_to_json(b))


def test_cv_confusion_sums_to_the_held_out_frame_count(clusters):
    from recognition.classify.train import cross_validated_scores, cv_confusion, label_order

    cfg = TrainConfig(seed=2, repeats=2, cv_folds=3, sweeps=1)
    m = train_expression_model(clusters[1], feature_schema="test-20", config=cfg)
    labels = label_order(clusters[1], "neutral")
    seqs = cross_validated_scores(clusters[1], labels, cfg)
    held = sum(len(s.truth) for s in seqs)
    conf = np.array(m.trained_with["cvConfusion"])
    assert conf.shape == (5, 5) and conf.sum() == held
    # Rows are true labels: each row sums to that label's held-out frames (neutral is replayed).
    truth = np.concatenate([s.truth for s in seqs])
    assert conf.sum(axis=1).tolist() == np.bincount(truth, minlength=5).tolist()
    again, recall = cv_confusion(seqs, m.hmm, 5)
    assert again.tolist() == conf.tolist()
    assert m.trained_with["cvRecall"] == {s: float(recall[i]) for i, s in enumerate(m.labels)}
    json.dumps(m.trained_with)  # plain JSON


def test_cv_confusion_is_diagonal_for_a_clearly_separable_set():
    centres = cluster_centres(4, 12, seed=51, separation=8.0)
    recs = demonstrations(centres, ("neutral", "a", "b", "c"), frames=30, noise=0.3, seed=52)
    m = train_expression_model(recs, feature_schema="separable", config=TrainConfig(seed=1, repeats=1, cv_folds=3, sweeps=1))
    conf = np.array(m.trained_with["cvConfusion"])
    # The HMM may need a frame to leave neutral at the start of each held-out block; allow that.
    off = conf - np.diag(np.diag(conf))
    assert off[1:, 1:].sum() == 0 and off[0].sum() == 0
    assert off.sum() <= 3 * 3  # at most one lag frame per expression block and fold
    assert all(r >= 0.9 for r in m.trained_with["cvRecall"].values())


def test_progress_reports_rising_fractions_from_zero_to_one(appearance):
    calls = []
    cfg = TrainConfig(seed=1, repeats=1, cv_folds=2, sweeps=1)
    train_expression_model(appearance[1], feature_schema=APPEARANCE_SCHEMA, config=cfg, progress=lambda f, s: calls.append((f, s)))
    fractions = [f for f, _ in calls]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert fractions == sorted(fractions) and all(isinstance(s, str) and s for _, s in calls)
    assert len(calls) >= 5


def test_cv_sequences_name_their_frames_in_play_order(clusters):
    from recognition.classify.train import _stack, cross_validated_scores, label_order

    cfg = TrainConfig(seed=2, repeats=1, cv_folds=3, sweeps=1)
    labels = label_order(clusters[1], "neutral")
    _, y = _stack(clusters[1], labels)
    seqs = cross_validated_scores(clusters[1], labels, cfg)
    for s in seqs:
        assert s.frames is not None and s.frames.shape == s.truth.shape
        assert s.truth.tolist() == y[s.frames].tolist()
    frames = np.concatenate([s.frames for s in seqs])
    # Every frame is held out in some fold; expression frames exactly once, neutral ones replayed.
    assert sorted(set(frames.tolist())) == list(range(len(y)))
    counts = np.bincount(frames, minlength=len(y))
    assert np.all(counts[y != 0] == 1) and np.all(counts[y == 0] >= 1)


# --- no leakage: every fitted transform of a fold sees that fold's training frames only -----------


def _fold_view(recs, cfg):
    from recognition.classify.train import _stack, feature_layout, label_order

    labels = label_order(recs, "neutral")
    x, y = _stack(recs, labels)
    return labels, x, feature_layout(APPEARANCE_SCHEMA, x.shape[1])


def test_each_fold_fits_selection_standardisation_pca_and_svms_on_its_training_frames(appearance, monkeypatch):
    import recognition.classify.train as train

    cfg = TrainConfig(seed=5, repeats=1, cv_folds=3, sweeps=1)
    labels, x_all, layout = _fold_view(appearance[1], cfg)
    seen: dict[str, list[np.ndarray]] = {"select_features": [], "_fit_input": [], "train_ensemble": []}

    def spy(name):
        real = getattr(train, name)

        def wrapper(x, *args, **kwargs):
            seen[name].append(np.array(x, copy=True))
            return real(x, *args, **kwargs)

        monkeypatch.setattr(train, name, wrapper)

    for name in seen:
        spy(name)
    seqs = train.cross_validated_scores(appearance[1], labels, cfg, layout=layout)
    assert len(seqs) == cfg.cv_folds
    rows = lambda a: {r.tobytes() for r in a}  # noqa: E731 (frames are distinct: i.i.d. noise)
    assert len(rows(x_all)) == len(x_all)
    for name, calls in seen.items():
        assert len(calls) == cfg.cv_folds, name
        for fold_x, seq in zip(calls, seqs):
            held = rows(x_all[seq.frames])
            assert not rows(fold_x) & held, f"{name} saw held-out frames"
            assert len(rows(fold_x)) == len(x_all) - len(held), f"{name} did not get every training frame"
    # The SVMs see the projection, so check the transforms' input and the selection's output.
    assert all(c.shape[1] == x_all.shape[1] for c in seen["select_features"] + seen["_fit_input"])


def _with_leak_region(recs, region_cols, fold_blocks, signal: bool):
    """Copies of ``recs`` whose hog region is 0 everywhere except, when ``signal``, on the frames
    fold 0 holds out, where it spells out the label (a feature only held-out frames carry)."""
    out = []
    for li, r in enumerate(recs):
        x = np.array(r.features, copy=True)
        x[:, region_cols] = 0.0
        if signal:
            x[np.ix_(fold_blocks(len(x)), region_cols)] = 10.0 * li * np.sign(np.sin(np.arange(region_cols.size) + li))
        out.append(LabelledRecording(x, r.labels))
    return out


def test_a_region_only_held_out_frames_carry_is_not_selected_by_their_fold(monkeypatch):
    import recognition.classify.train as train

    cfg = TrainConfig(seed=6, repeats=1, cv_folds=3, sweeps=1)
    # The labels live in eq5 only; every hog region is noise but the leak region.
    centres = np.zeros((4, 4366))
    centres[:, :10] = cluster_centres(4, 10, seed=61, separation=2.0)
    recs = demonstrations(centres, ("neutral", "a", "b", "c"), frames=24, noise=1.0, seed=62)
    labels, _, layout = _fold_view(recs, cfg)
    groups, _ = train._region_groups(layout)
    cols = groups[5]
    first_block = lambda n: np.array_split(np.arange(n), cfg.cv_folds)[0]  # noqa: E731 (what fold 0 holds out)
    leaky = _with_leak_region(recs, cols, first_block, signal=True)
    plain = _with_leak_region(recs, cols, first_block, signal=False)

    def fold0(recs):
        return train.cross_validated_scores(recs, labels, cfg, layout=layout)[0].scores

    # Fitted inside the fold, nothing of fold 0's model depends on its held-out frames: both data
    # sets have the same training frames for it, so it must score its held-out frames identically.
    np.testing.assert_array_equal(fold0(leaky), fold0(plain))
    # The check can fail: a selection fitted once on all frames (as training did before) keeps the
    # region for the leaky set only, and fold 0's model changes with its held-out frames.
    real = train.select_features
    x_leaky, y_leaky = train._stack(leaky, labels)
    assert 5 in real(x_leaky, y_leaky, len(labels), layout, cfg)[1]["hog"]

    def fold0_selected_on_all_frames(recs):
        everywhere = real(*train._stack(recs, labels), len(labels), layout, cfg)
        monkeypatch.setattr(train, "select_features", lambda *a, **k: everywhere)
        return fold0(recs)

    assert not np.array_equal(fold0_selected_on_all_frames(leaky), fold0_selected_on_all_frames(plain))


def test_written_models_are_what_the_model_document_describes(model5, appearance_model):
    # The pydantic document (recognition/classify/model_document.py) is the format's one description:
    # what model_to_json writes must be an instance of it, with and without an input transform,
    # and dumping the document gives the same JSON back (nothing dropped or renamed).
    from recognition.classify.model_document import ExpressionModelDocument

    for model in (model5, appearance_model):
        data = json.loads(json.dumps(model_to_json(model)))
        doc = ExpressionModelDocument.model_validate(data)
        assert json.dumps(doc.model_dump(mode="json"), sort_keys=True) == json.dumps(data, sort_keys=True)


@pytest.mark.parametrize(
    "path,value",
    [(("labels",), ["neutral"]), (("hmm", "temperature"), 0.0), (("beta",), 1.0), (("featureCount",), 0), (("version",), 2)],
)
def test_the_model_document_refuses_what_the_loader_refuses(path, value):
    # Faults a schema can say are refused by the schema too, so the published JSON Schema
    # (docs/formats/expression-model.v1.schema.json) tells a tool's author the same rules.
    from pydantic import ValidationError

    from recognition.classify.model_document import ExpressionModelDocument

    with pytest.raises(ModelFormatError):
        model_from_json(_mutate(path, value))
    with pytest.raises(ValidationError):
        ExpressionModelDocument.model_validate(_mutate(path, value))
