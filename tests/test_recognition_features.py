"""recognition.features: normalisation invariance, degenerate input, HoG/LBP known patterns,
schema sizes, region selection, and the shared vectors (tests/vectors/features.v1.json).

If the vectors test fails after an intended change, regenerate with
`python -m recognition.vectors_features`, bump FEATURE_SCHEMA_VERSION when values changed, and
rerun the TypeScript parity test (web/src/features/parity.test.ts).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from recognition import vectors_features as vf
from recognition.features import (BLOCK_NAMES, D_BAR_PX, EQ5_NAMES, EQ5_STRICT_COUNT, EYES_MID_CROP_PX, FEATURE_BLOCKS,
                                  FeatureError, REGIONS, apply_region_selection, block_size, concat_blocks,
                                  extract_features, geometric_eq5, hog_features, hog_region_groups, lbp_features,
                                  make_crop, mesh_features, normalize_face, select_groups)
from recognition.features.appearance import HOG_BINS, HOG_SIZE, LBP_BINS, LBP_UNIFORM_LABEL, hog_cell_histograms
from recognition.features.landmarks import LEFT_EYE_CONTOUR, RIGHT_EYE_CONTOUR

REC = json.loads(vf.RECORDING_PATH.read_text())
W, H = REC["image_width_px"], REC["image_height_px"]
FACE = np.array(REC["landmarks_normalized"])
SHAPES = np.array(REC["blendshapes"])


def geo(points, w=W, h=H):
    f = normalize_face(points, w, h)
    return np.concatenate([geometric_eq5(f.landmarks_crop_px), mesh_features(f.landmarks_crop_px)])


# --- normalisation -------------------------------------------------------------------------------

def test_eyes_land_on_the_fixed_row_at_the_fixed_distance():
    f = normalize_face(FACE, W, H)
    p = f.landmarks_crop_px
    right, left = p[list(RIGHT_EYE_CONTOUR), :2].mean(0), p[list(LEFT_EYE_CONTOUR), :2].mean(0)
    np.testing.assert_allclose(right, [EYES_MID_CROP_PX[0] - D_BAR_PX / 2, EYES_MID_CROP_PX[1]], atol=1e-9)
    np.testing.assert_allclose(left, [EYES_MID_CROP_PX[0] + D_BAR_PX / 2, EYES_MID_CROP_PX[1]], atol=1e-9)
    # The matrix and the landmark mapping agree.
    px = FACE[:, :2] * [W, H]
    np.testing.assert_allclose(px @ f.matrix_px_to_crop[:, :2].T + f.matrix_px_to_crop[:, 2], p[:, :2], atol=1e-9)


def test_whole_face_fits_in_the_crop():
    p = normalize_face(FACE, W, H).landmarks_crop_px
    assert p[:, :2].min() > 0 and p[:, :2].max() < 100


@pytest.mark.parametrize("seed", range(8))
def test_invariant_to_translation_scale_roll_and_image_size(seed):
    rng = np.random.default_rng(seed)
    ref = geo(FACE)
    angle, scale = rng.uniform(-0.35, 0.35), rng.uniform(0.4, 2.0)
    nw, nh = int(rng.integers(320, 1920)), int(rng.integers(240, 1080))
    shift = rng.uniform(-100, 100, size=2)
    moved = vf.similarity_copy(FACE, W, H, nw, nh, angle, scale, tuple(shift))
    np.testing.assert_allclose(geo(moved, nw, nh), ref, atol=1e-8)
    f = normalize_face(moved, nw, nh)
    assert f.roll_rad == pytest.approx(normalize_face(FACE, W, H).roll_rad + angle, abs=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_small_landmark_noise_moves_features_a_little(seed):
    rng = np.random.default_rng(100 + seed)
    noisy = FACE + rng.normal(0, 0.0003, size=FACE.shape)  # about 0.2 px in a 640 px image
    assert np.abs(geo(noisy) - geo(FACE)).max() < 1.5


@pytest.mark.parametrize("points,w,h,reason", [
    (None, W, H, "no_face"),
    (FACE[:100], W, H, "too_few_landmarks"),
    (FACE[:, :2], W, H, "too_few_landmarks"),
    (np.where(np.arange(478)[:, None] == 5, np.nan, FACE), W, H, "non_finite"),
    (np.where(np.arange(478)[:, None] == 5, np.inf, FACE), W, H, "non_finite"),
    (FACE, 0, H, "bad_image_size"),
    (FACE, W, float("nan"), "bad_image_size"),
    (np.tile(FACE[:1], (478, 1)), W, H, "degenerate_eyes"),
])
def test_degenerate_input_raises_a_typed_error(points, w, h, reason):
    with pytest.raises(FeatureError) as e:
        normalize_face(points, w, h)
    assert e.value.reason == reason


def test_eyes_closer_than_a_pixel_are_degenerate():
    pts = FACE.copy()
    left = list(LEFT_EYE_CONTOUR)
    right = list(RIGHT_EYE_CONTOUR)
    pts[left] = pts[right] + [0.5 / W, 0, 0]
    with pytest.raises(FeatureError, match="degenerate_eyes"):
        normalize_face(pts, W, H)


def test_bad_blendshapes_and_bad_crop_raise():
    f = normalize_face(FACE, W, H)
    with pytest.raises(FeatureError, match="bad_blendshapes"):
        extract_features(f, SHAPES[:51])
    with pytest.raises(FeatureError, match="bad_blendshapes"):
        extract_features(f, np.where(np.arange(52) == 3, np.nan, SHAPES))
    with pytest.raises(FeatureError, match="bad_crop"):
        extract_features(f, SHAPES, np.zeros((100, 100), dtype=np.float32))


# --- geometry ------------------------------------------------------------------------------------

def test_eq5_count_and_signs_on_a_real_face():
    v = geometric_eq5(normalize_face(FACE, W, H).landmarks_crop_px)
    assert len(EQ5_NAMES) == 10 and EQ5_STRICT_COUNT == 9 and EQ5_NAMES[9] == "nose_width"
    assert v.shape == (10,) and np.all(v > 0)
    # Left / right pairs of a near-symmetric neutral face agree roughly.
    for a, b in ((0, 1), (2, 3), (7, 8)):
        assert abs(v[a] - v[b]) < 0.15 * max(v[a], v[b])


def test_closing_the_eyes_shrinks_only_the_eyelid_heights():
    case = {c["name"]: c for c in json.loads(vf.VECTORS_PATH.read_text())["cases"]}
    open_, closed = np.array(case["real_face"]["expected"]["eq5"]), np.array(case["closed_eyes"]["expected"]["eq5"])
    assert closed[2] < 0.1 * open_[2] and closed[3] < 0.1 * open_[3]
    assert np.abs(closed[5:] - open_[5:]).max() < 1.0


# --- appearance ----------------------------------------------------------------------------------

def test_vertical_edge_votes_into_the_horizontal_gradient_bin():
    crop = np.zeros((100, 100), dtype=np.uint8)
    crop[:, 50:] = 200
    cells = hog_cell_histograms(crop)
    # Columns 49 and 50 see the step; they lie in cell columns (49 - 2) // 12 = 3 and 4.
    assert np.all(cells[:, 3:5, 0] > 0) and np.allclose(cells[:, 3:5, 1:], 0)
    assert np.allclose(np.delete(cells, [3, 4], axis=1), 0)


def test_horizontal_edge_votes_into_the_vertical_gradient_bins():
    crop = np.zeros((100, 100), dtype=np.uint8)
    crop[50:, :] = 200
    cells = hog_cell_histograms(crop)
    # 90 degrees sits half-way between the centres of bins 4 (80) and 5 (100).
    np.testing.assert_allclose(cells[4, :, 4], cells[4, :, 5])
    assert np.all(cells[4, :, 4] > 0) and np.allclose(np.delete(cells[4], [4, 5], axis=1), 0)


def test_hog_is_finite_and_bounded_even_on_a_flat_crop():
    for crop in (np.full((100, 100), 77, dtype=np.uint8), make_crop(np.zeros((50, 60, 3), np.uint8), np.eye(2, 3))):
        v = hog_features(crop)
        assert v.shape == (HOG_SIZE,) and np.all(np.isfinite(v)) and np.allclose(v, 0)


def test_hog_region_norms_are_below_one():
    v = hog_features(vf.crop_from_b64(REC["crop_grey_b64"]))
    for idx in hog_region_groups():
        assert 0.9 < np.linalg.norm(v[idx]) < 1.0


def test_lbp_flat_crop_is_all_ones_code_and_histograms_sum_to_one():
    v = lbp_features(np.full((100, 100), 9, dtype=np.uint8)).reshape(len(REGIONS), LBP_BINS)
    np.testing.assert_allclose(v.sum(axis=1), 1.0)
    assert np.all(v[:, LBP_UNIFORM_LABEL[255]] == 1.0)


def test_lbp_uniform_table_and_known_codes():
    assert LBP_UNIFORM_LABEL[0] == 0 and LBP_UNIFORM_LABEL[255] == 57
    assert LBP_UNIFORM_LABEL[0b01010101] == 58  # 8 transitions: non-uniform
    assert np.bincount(LBP_UNIFORM_LABEL, minlength=59)[58] == 256 - 58


def test_lbp_vertical_edge_code():
    crop = np.zeros((100, 100), dtype=np.uint8)
    crop[:, 50:] = 200
    v = lbp_features(crop).reshape(len(REGIONS), LBP_BINS)
    # Bright pixels at x = 50 have their three left neighbours (p = 3, 4, 5) darker: code 0b11000111.
    # x = 50 is 1 of the 12 columns of cell column 4; everything else ties (>=) and codes 255.
    assert v[4, LBP_UNIFORM_LABEL[0b11000111]] == pytest.approx(1 / 12)
    assert v[4, LBP_UNIFORM_LABEL[255]] == pytest.approx(11 / 12)


def test_regions_follow_the_documented_order():
    assert len(REGIONS) == 64 + 56 + 56 + 49
    assert REGIONS[0] == (0, 0, 1, 1) and REGIONS[64] == (0, 0, 2, 1) and REGIONS[120] == (0, 0, 1, 2)
    assert REGIONS[176] == (0, 0, 2, 2) and REGIONS[-1] == (6, 6, 2, 2)


# --- schema --------------------------------------------------------------------------------------

def test_schema_block_sizes():
    # cnn is appended: the blocks before it keep their offsets in every existing v1 vector.
    assert BLOCK_NAMES == ("eq5", "mesh", "blendshapes", "hog", "lbp", "cnn")
    assert [b.size for b in FEATURE_BLOCKS] == [10, 41, 52, 4356, 13275, 256]
    own = [b.name for b in FEATURE_BLOCKS if b.kind != "cnn"]  # cnn comes from the canonical network
    f = normalize_face(FACE, W, H)
    blocks = extract_features(f, SHAPES, vf.crop_from_b64(REC["crop_grey_b64"]))
    assert {k: v.size for k, v in blocks.items()} == {n: block_size(n) for n in own}
    assert concat_blocks(blocks, own).size == sum(block_size(n) for n in own)
    assert all(np.all(np.isfinite(v)) for v in blocks.values())
    assert set(extract_features(f)) == {"eq5", "mesh"}


# --- region selection (eq. 6-8) ------------------------------------------------------------------

def test_group_sparse_selection_keeps_only_the_informative_groups():
    rng = np.random.default_rng(0)
    n, G, k = 300, 20, 6
    X = rng.normal(size=(n, G * k))
    groups = [np.arange(j * k, (j + 1) * k) for j in range(G)]
    Y = np.stack([X[:, groups[3]].sum(1) + 0.3 * rng.normal(size=n) > 0,
                  X[:, groups[11]] @ np.array([1, -1, 1, -1, 1, -1.0]) + 0.3 * rng.normal(size=n) > 0], axis=1)
    sel = select_groups(X, Y, groups, lam=0.1)
    assert sel.selected == (3, 11)
    again = select_groups(X, Y, groups, lam=0.1)
    np.testing.assert_array_equal(sel.weights, again.weights)  # deterministic
    # Without the penalty nothing is pruned.
    assert len(select_groups(X, Y, groups, lam=0.0, max_iter=300).selected) == G


def test_apply_region_selection_slices_regions():
    v = np.arange(HOG_SIZE, dtype=float)
    out = apply_region_selection(v, "hog", [1, 64, 224])
    assert out.size == HOG_BINS + 2 * HOG_BINS + 4 * HOG_BINS
    assert out[0] == HOG_BINS and out[HOG_BINS] == 64 * HOG_BINS
    lbp = np.arange(len(REGIONS) * LBP_BINS, dtype=float)
    np.testing.assert_array_equal(apply_region_selection(lbp, "lbp", [2]), lbp[2 * LBP_BINS:3 * LBP_BINS])
    with pytest.raises(IndexError):
        apply_region_selection(v, "hog", [225])


# --- shared vectors ------------------------------------------------------------------------------

def test_crop_maps_the_eyes_to_the_matrix_positions():
    """make_crop honours the continuous-pixel convention: a bright dot at an image point lands
    where the matrix sends it."""
    img = np.zeros((200, 300), dtype=np.uint8)
    img[120, 170] = 255  # pixel centre (170.5, 120.5)
    m = np.array([[0.8, 0.2, -100.0], [-0.2, 0.8, -20.0]])
    crop = make_crop(img, m)
    want = m[:, :2] @ [170.5, 120.5] + m[:, 2]
    y, x = np.unravel_index(np.argmax(crop), crop.shape)
    assert abs(x + 0.5 - want[0]) <= 0.75 and abs(y + 0.5 - want[1]) <= 0.75


def test_python_matches_the_shared_vectors():
    doc = json.loads(vf.VECTORS_PATH.read_text())
    assert doc["format"] == "mimic.features-vectors" and doc["version"] == 1
    tol = doc["tolerance"]
    hint = "regenerate with `python -m recognition.vectors_features`"
    for case in doc["cases"]:
        got = vf.compute_expected(case["input"])
        assert set(got) == set(case["expected"]), f"{case['name']}: keys differ; {hint}"
        for key, want in case["expected"].items():
            if key == "error":
                assert got[key] == want, f"{case['name']}: {got[key]} != {want}; {hint}"
                continue
            np.testing.assert_allclose(np.array(got[key], dtype=float), np.array(want, dtype=float),
                                       atol=tol["abs"], rtol=tol["rel"], err_msg=f"{case['name']}.{key}; {hint}")
    assert doc["schema"]["version"] == 1 and [b["size"] for b in doc["schema"]["blocks"]] == [10, 41, 52, 4356, 13275, 256]


def test_vectors_file_is_regenerated_bit_identically():
    assert vf.dumps(vf.build()) == vf.VECTORS_PATH.read_text(), "run `python -m recognition.vectors_features`"
    assert vf.VECTORS_PATH.stat().st_size < 1_500_000
    assert math.isclose(D_BAR_PX, 36.0)
