"""OBJ/CSV import (training.vae.dataset) and the least-squares blendweight solve (training.vae.blendweights)."""

from __future__ import annotations

import numpy as np
import pytest

from training.vae.blendweights import fill_missing_blendweights, rigid_align, solve_blendweights
from training.vae.dataset import DatasetError, export_csv, load_csv, read_obj, split_identities, write_obj
from training.vae.synthetic import FaceData
from common.blendshapes import BLENDSHAPE_COUNT, BLENDSHAPE_INDEX, BLENDSHAPE_NAMES

V = 30  # a small shared topology: the importer does not need MediaPipe's


def _toy(n_ids=3, seed=0, weights=True):
    """A toy dataset whose expressions are exactly linear in 5 basis shapes (known weights)."""
    rng = np.random.default_rng(seed)
    basis = np.zeros((BLENDSHAPE_COUNT, V, 3))
    active = [BLENDSHAPE_INDEX[n] for n in ("jawOpen", "mouthSmileLeft", "eyeBlinkRight", "browInnerUp", "cheekPuff")]
    basis[active] = rng.normal(size=(len(active), V, 3))
    neutrals = rng.normal(size=(n_ids, V, 3)) * 5
    ident, w, meshes, names = [], [], [], []
    for i in range(n_ids):
        for j in range(6):
            b = np.zeros(BLENDSHAPE_COUNT)
            if j:
                b[active] = rng.uniform(0, 1, len(active)) * (rng.random(len(active)) < 0.6)
            ident.append(i)
            w.append(b)
            meshes.append(neutrals[i] + np.einsum("k,kvc->vc", b, basis))
            names.append("neutral" if j == 0 else f"e{j}")
    data = FaceData(neutrals, np.array(ident), np.array(w), np.array(meshes), [f"id{i}" for i in range(n_ids)], names)
    return data, basis, active


def test_obj_round_trip(tmp_path):
    v = np.random.default_rng(1).normal(size=(V, 3))
    tris = np.array([[0, 1, 2], [2, 3, 4]])
    write_obj(tmp_path / "a.obj", v, tris)
    v2, t2 = read_obj(tmp_path / "a.obj")
    np.testing.assert_allclose(v2, v, atol=1e-6)
    np.testing.assert_array_equal(t2, tris)


def test_csv_round_trip_and_split(tmp_path):
    data, _, _ = _toy()
    csv_path = export_csv(data, tmp_path / "ds")
    back = load_csv(csv_path)
    assert back.identity_names == data.identity_names
    np.testing.assert_allclose(back.meshes, data.meshes, atol=1e-5)
    np.testing.assert_allclose(back.weights, data.weights, atol=1e-5)
    train, test = split_identities(back, 1)
    assert (train.n_identities, test.n_identities) == (2, 1)
    assert test.identity_names == ["id2"] and set(test.identity.tolist()) == {0}


def test_malformed_obj_names_file_and_line(tmp_path):
    data, _, _ = _toy(n_ids=1)
    csv_path = export_csv(data, tmp_path / "ds")
    obj = tmp_path / "ds" / "id0" / "e2.obj"
    lines = obj.read_text().splitlines()
    lines[3] = "v 1.0 oops 2.0"
    obj.write_text("\n".join(lines) + "\n")
    with pytest.raises(DatasetError, match=r"e2\.obj:4: vertex coordinates are not numbers"):
        load_csv(csv_path)


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda rows: [rows[0].replace("obj", "mesh")] + rows[1:], "missing column"),
        (lambda rows: [rows[0]] + [r for r in rows[1:] if ",neutral," not in r], "without a 'neutral' row"),
        (lambda rows: rows[:2] + [rows[1]] + rows[2:], "second neutral row"),
        (lambda rows: [rows[0]] + [rows[1].replace("id0/neutral.obj", "id0/nope.obj")] + rows[2:], "not found"),
    ],
)
def test_malformed_csv_gives_a_clear_error(tmp_path, mutate, message):
    data, _, _ = _toy(n_ids=1)
    csv_path = export_csv(data, tmp_path / "ds")
    rows = csv_path.read_text().splitlines()
    csv_path.write_text("\n".join(mutate(rows)) + "\n")
    with pytest.raises(DatasetError, match=message):
        load_csv(csv_path)


def test_vertex_count_mismatch(tmp_path):
    data, _, _ = _toy(n_ids=1)
    csv_path = export_csv(data, tmp_path / "ds")
    write_obj(tmp_path / "ds" / "id0" / "e1.obj", np.zeros((V - 1, 3)))
    with pytest.raises(DatasetError, match="shared topology|share one topology"):
        load_csv(csv_path)


def test_blendweight_solve_recovers_known_weights():
    data, basis, active = _toy()
    deltas = data.meshes - data.neutrals[data.identity]
    solved = solve_blendweights(deltas, basis)
    np.testing.assert_allclose(solved, data.weights, atol=1e-6)
    # bounded: a delta beyond the range clips to the bound instead of extrapolating
    b = np.zeros(BLENDSHAPE_COUNT)
    b[active[0]] = 1.7
    assert solve_blendweights(np.einsum("k,kvc->vc", b, basis), basis)[active[0]] == pytest.approx(1.0)
    assert solve_blendweights(np.einsum("k,kvc->vc", b, basis), basis, bounds=None)[active[0]] == pytest.approx(1.7)


def test_rigid_alignment_undoes_head_motion():
    rng = np.random.default_rng(3)
    target = rng.normal(size=(V, 3))
    a = 0.3
    r = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    moved = target @ r.T + [1.0, -2.0, 0.5]
    np.testing.assert_allclose(rigid_align(moved, target), target, atol=1e-9)


def test_missing_blendweights_are_solved_on_import(tmp_path):
    """Rows without blendweights (empty cells) are stabilised and solved against the others' basis."""
    data, _, _ = _toy(n_ids=6, seed=2)
    truth = data.weights.copy()
    csv_path = export_csv(data, tmp_path / "ds")
    rows = csv_path.read_text().splitlines()
    blank = [r for r in range(1, len(rows)) if rows[r].split(",")[1] == "e3"]
    for r in blank:
        cells = rows[r].split(",")
        rows[r] = ",".join(cells[:3] + [""] * BLENDSHAPE_COUNT)
    csv_path.write_text("\n".join(rows) + "\n")
    back = load_csv(csv_path)
    solved = [r - 1 for r in blank]
    np.testing.assert_allclose(back.weights[solved], truth[solved], atol=1e-3)


def test_key_shapes_named_after_blendshapes_give_the_basis():
    data, basis, active = _toy(n_ids=2, seed=4)
    # identity 0 and 1 each get one-hot key shapes named after their blendshape, weights unknown
    rows = []
    for i in range(2):
        for k in active:
            rows.append((i, BLENDSHAPE_NAMES[k], data.neutrals[i] + basis[k]))
    extra = np.zeros(BLENDSHAPE_COUNT)
    extra[active[:2]] = [0.3, 0.8]
    rows.append((0, "mix", data.neutrals[0] + np.einsum("k,kvc->vc", extra, basis)))
    ds = FaceData(data.neutrals, np.array([r[0] for r in rows]), np.full((len(rows), BLENDSHAPE_COUNT), np.nan),
                  np.array([r[2] for r in rows]), data.identity_names[:2], [r[1] for r in rows])
    assert fill_missing_blendweights(ds) == 1
    np.testing.assert_allclose(ds.weights[-1], extra, atol=1e-6)
