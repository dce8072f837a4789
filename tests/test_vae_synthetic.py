"""The synthetic face generator (training.vae.synthetic): shapes, determinism, nonlinearity."""

from __future__ import annotations

import numpy as np
import pytest

from common.blendshapes import BLENDSHAPE_COUNT, BLENDSHAPE_INDEX
from training.vae.topology import TopologyMissing, load_topology


@pytest.fixture(scope="module")
def syn():
    try:
        load_topology()
    except TopologyMissing as exc:
        pytest.skip(str(exc))
    from training.vae import synthetic

    return synthetic


def test_shapes_and_ranges(syn):
    data = syn.generate(4, 6, seed=3)
    assert data.neutrals.shape == (4, 468, 3)
    assert data.meshes.shape == (4 * 7, 468, 3)
    assert data.weights.shape == (4 * 7, BLENDSHAPE_COUNT)
    assert data.identity.tolist() == [i for i in range(4) for _ in range(7)]
    assert np.all(np.isfinite(data.meshes))
    assert data.weights.min() >= 0 and data.weights.max() <= 1
    assert np.all(data.weights[:, 0] == 0)  # _neutral has no shape
    neutral_rows = [r for r, n in enumerate(data.expression_names) if n == "neutral"]
    assert len(neutral_rows) == 4
    np.testing.assert_array_equal(data.meshes[neutral_rows], data.neutrals)


def test_deterministic_for_a_seed(syn):
    a, b, c = syn.generate(3, 4, seed=11), syn.generate(3, 4, seed=11), syn.generate(3, 4, seed=12)
    np.testing.assert_array_equal(a.meshes, b.meshes)
    np.testing.assert_array_equal(a.weights, b.weights)
    assert not np.allclose(a.meshes, c.meshes)


def test_identities_vary_smoothly(syn):
    v0 = load_topology().vertices
    rng = np.random.default_rng(0)
    neutrals, _ = syn.sample_identities(8, rng)
    disp = np.linalg.norm(neutrals - v0, axis=-1)
    assert 0.1 < disp.mean() < 0.6  # a few millimetres on average (cm units)
    assert disp.max() < 2.0
    # smooth: neighbouring vertices move alike (edge-length change small against the displacement)
    tris = load_topology().triangles
    e0 = np.linalg.norm(v0[tris[:, 0]] - v0[tris[:, 1]], axis=-1)
    e = np.linalg.norm(neutrals[:, tris[:, 0]] - neutrals[:, tris[:, 1]], axis=-1)
    assert np.abs(e / e0 - 1).mean() < 0.1


def test_expressions_move_the_right_parts(syn):
    neutral = load_topology().vertices.copy()
    b = np.zeros(BLENDSHAPE_COUNT)
    b[BLENDSHAPE_INDEX["jawOpen"]] = 1.0
    opened = syn.apply_rig(neutral, b)
    assert opened[152, 1] < neutral[152, 1] - 2.0  # chin down by centimetres
    assert abs(opened[10, 1] - neutral[10, 1]) < 1e-3  # forehead still
    b[:] = 0
    b[BLENDSHAPE_INDEX["eyeBlinkLeft"]] = 1.0
    blink = syn.apply_rig(neutral, b)
    gap0 = neutral[386, 1] - neutral[374, 1]
    assert blink[386, 1] - blink[374, 1] < 0.25 * gap0  # left lids (nearly) meet
    np.testing.assert_allclose(blink[159], neutral[159], atol=1e-6)  # right eye untouched


def test_a_linear_model_cannot_represent_the_rig(syn):
    """Best affine fit in the controls, per identity and on many samples, leaves a clear residual."""
    from training.vae.linear import LinearBlendshapeModel

    rng = np.random.default_rng(5)
    neutral = syn.sample_identities(1, rng)[0][0]
    w = syn.sample_blendweights(400, rng)
    meshes = np.stack([syn.apply_rig(neutral, x) for x in w])
    lin = LinearBlendshapeModel.fit(neutral[None], np.zeros(len(w), dtype=int), w, meshes)
    resid = np.linalg.norm(lin.predict(np.repeat(neutral[None], len(w), 0), w) - meshes, axis=-1).mean()
    motion = np.linalg.norm(meshes - neutral, axis=-1).mean()
    assert resid > 0.05 * motion and resid > 0.005, (resid, motion)  # > 5 % of the motion, > 0.05 mm
    # and a single control is nonlinear along its own range: half a jaw opening is not half the displacement
    b = np.zeros(BLENDSHAPE_COUNT)
    b[BLENDSHAPE_INDEX["jawOpen"]] = 1.0
    full = syn.apply_rig(neutral, b) - neutral
    half = syn.apply_rig(neutral, 0.5 * b) - neutral
    assert np.linalg.norm(half - 0.5 * full, axis=-1).max() > 0.3  # > 3 mm at the chin
