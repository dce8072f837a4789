"""DeepExpr's retrieval distance and score (recognition/retrieval/metrics.py), and its shared vectors."""

from __future__ import annotations

import numpy as np
import pytest

from recognition import vectors_retrieval
from recognition.retrieval import (
    deepexpr_distances,
    expression_distribution,
    geometric_distances,
    js_distance,
    js_distances,
    normalised_rank,
    relative_geometry,
)


def test_vectors_file_is_current():
    committed = vectors_retrieval.OUTPUT.read_text()
    assert committed == vectors_retrieval.render(vectors_retrieval.build_vectors()), f"run {vectors_retrieval.GENERATOR}"


def test_the_score_is_zero_when_the_relevant_entries_come_first_and_worst_when_last():
    d = [0.1, 0.2, 0.3, 0.4, 0.5]
    assert normalised_rank(d, [True, True, False, False, False]) == 0
    assert normalised_rank(d, [False, False, False, True, True]) == pytest.approx(3 / 5)  # (N − N_rel) / N
    assert normalised_rank(d, [True] * 5) == 0
    # One relevant entry in the middle of a shuffled database: its rank alone decides.
    assert normalised_rank([0.5, 0.1, 0.3, 0.4, 0.2], [False, False, True, False, False]) == pytest.approx((3 - 1) / 5)


def test_ties_keep_database_order():
    assert normalised_rank([0.2, 0.2, 0.2], [False, True, False]) == pytest.approx(1 / 3)


def test_the_score_refuses_what_it_cannot_measure():
    with pytest.raises(ValueError, match="no relevant entry"):
        normalised_rank([0.1, 0.2], [False, False])
    with pytest.raises(ValueError, match="2 distances but 3 relevance flags"):
        normalised_rank([0.1, 0.2], [True, False, False])


def test_js_distance_is_a_bounded_symmetric_distance():
    rng = np.random.default_rng(0)
    p, q = (expression_distribution(rng.normal(size=12)) for _ in range(2))
    assert js_distance(p, p) == pytest.approx(0, abs=1e-12)
    assert js_distance(p, q) == pytest.approx(js_distance(q, p))
    assert 0 < js_distance(p, q) <= 1
    disjoint = js_distance(expression_distribution([1, 0, 0]), expression_distribution([0, 0, 1]))
    assert disjoint == pytest.approx(1, abs=1e-6)
    with pytest.raises(ValueError, match="differ in length"):
        js_distance(p, p[:5])


def test_geometry_compares_how_much_each_face_moved_not_its_proportions():
    # A cartoon with a mouth three times as wide that opens it three times as far moved as much as the human.
    human_neutral, human = np.array([10.0, 4.0, 2.0]), np.array([12.0, 4.0, 3.0])
    cartoon_neutral, cartoon = 3 * human_neutral, 3 * human
    h, c = relative_geometry(human, human_neutral), relative_geometry(cartoon, cartoon_neutral)
    assert geometric_distances(h, c[None, :])[0] == pytest.approx(0)
    # A zero neutral (a closed mouth's height) does not divide by zero.
    assert np.all(np.isfinite(relative_geometry([1.0, 2.0], [0.0, 2.0])))


def test_deepexpr_weights_pick_expression_only_geometry_only_or_both():
    query_e, query_g = expression_distribution([5, 1, 1]), np.array([0.5, 0.0])
    db_e = np.array([expression_distribution(v) for v in ([5, 1, 1], [1, 5, 1], [1, 1, 5])])
    db_g = np.array([[-0.5, 0.0], [0.5, 0.0], [0.0, 1.0]])
    expression_only = deepexpr_distances(query_e, query_g, db_e, db_g, 1.0, 0.0)
    geometry_only = deepexpr_distances(query_e, query_g, db_e, db_g, 0.0, 1.0)
    assert int(np.argmin(expression_only)) == 0 and int(np.argmin(geometry_only)) == 1
    both = deepexpr_distances(query_e, query_g, db_e, db_g, 0.5, 0.5)
    assert np.all((0 <= both) & (both <= 1)) and np.max(geometry_only) == pytest.approx(1)


def test_js_distances_is_js_distance_row_by_row():
    rng = np.random.default_rng(5)
    q = expression_distribution(rng.random(9))
    db = np.stack([expression_distribution(np.where(rng.random(9) < 0.3, 0.0, rng.random(9))) for _ in range(20)])
    np.testing.assert_allclose(js_distances(q, db), [js_distance(q, row) for row in db], rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="rows have 9 values, the query 4"):
        js_distances(q[:4], db)
