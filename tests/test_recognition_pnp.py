"""recognition.pose: the head-pose PnP solve (EPnP + Levenberg–Marquardt) against OpenCV's
cv2.solvePnP and the ground truth on the shared vectors (tests/vectors/pnp.v1.json), the head-angle
convention, and the errors for input it cannot solve.

If the vectors test fails after an intended change, regenerate with `python -m recognition.vectors_pnp`
and rerun the TypeScript parity test (web/src/rig/pnp.test.ts).
"""

from __future__ import annotations

import json
import math

import cv2
import numpy as np
import pytest

from recognition import vectors_pnp
from recognition.pose import MIN_POINTS, MIN_POINTS_NON_PLANAR, head_angles_deg, rodrigues_to_rotation, rotation_from_head_angles, rotation_to_rodrigues, solve_epnp, solve_pnp

DOC = json.loads(vectors_pnp.OUTPUT.read_text())
TOL = DOC["tolerance"]
CASES = DOC["cases"]


def rotation_difference_deg(a, b) -> float:
    """Angle of a^T b: Rodrigues vectors near 180° (every head pose in OpenCV's frame) can flip sign."""
    return math.degrees(float(np.linalg.norm(rotation_to_rodrigues(np.asarray(a).T @ np.asarray(b)))))


def within(rotation, tvec, pose, bound, what):
    d_rot = rotation_difference_deg(rotation, rodrigues_to_rotation(pose["rvec"]))
    d_t = float(np.linalg.norm(np.asarray(tvec) - pose["tvec"]))
    assert d_rot <= bound["rotationDeg"], f"{what}: rotation differs by {d_rot:.3g}°"
    assert d_t <= bound["translationCm"], f"{what}: translation differs by {d_t:.3g} cm"


def inputs(case):
    return np.array(case["objectPoints"]), np.array(case["imagePoints"]), np.array(case["camera"]).reshape(3, 3)


def project(points, rotation, tvec, k):
    cam = points @ np.asarray(rotation).T + tvec
    return (cam[:, :2] / cam[:, 2:]) @ k[:2, :2].T + k[:2, 2]


def pixel_cost(obj, img, k, rotation, tvec) -> float:
    return float(((project(obj, rotation, tvec, k) - img) ** 2).sum())


def face(n=None):
    points = vectors_pnp.face_points()
    return points if n is None else points[:n]


# --- the shared vectors --------------------------------------------------------------------------

def test_vectors_file_is_current():
    committed = vectors_pnp.OUTPUT.read_text()
    assert committed == vectors_pnp.render(vectors_pnp.build_vectors()), f"run {vectors_pnp.GENERATOR}"


def test_vectors_cover_noise_levels_planar_sets_and_the_landmark_subset():
    assert {c["noisePx"] for c in CASES} == {0.0, 0.5, 2.0}
    assert sum(c["expect"]["planar"] for c in CASES) >= 3
    assert 20 <= len(DOC["landmarkIndices"]) <= 40 and len(DOC["landmarkNames"]) == len(DOC["landmarkIndices"])
    assert max(len(c["objectPoints"]) for c in CASES) == len(DOC["landmarkIndices"])


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_the_solver_agrees_with_opencv_iterative_at_a_lower_or_equal_error(case):
    obj, img, k = inputs(case)
    res = solve_pnp(obj, img, k)
    within(res.rotation, res.tvec, case["opencv"]["iterative"], TOL["opencvIterative"], "vs cv2 SOLVEPNP_ITERATIVE")
    # Same cost, OpenCV stops earlier: it never ends below our error.
    ours = pixel_cost(obj, img, k, res.rotation, res.tvec)
    theirs = pixel_cost(obj, img, k, rodrigues_to_rotation(case["opencv"]["iterative"]["rvec"]), case["opencv"]["iterative"]["tvec"])
    assert ours <= theirs * (1 + 1e-9) + 1e-10  # slack: squared px at the inputs' rounding
    assert res.reprojection_rms_px == pytest.approx(math.sqrt(ours / len(obj)), rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_epnp_agrees_with_opencv_epnp_on_non_planar_points(case):
    obj, img, k = inputs(case)
    epnp = solve_epnp(obj, img, k)
    assert epnp.iterations == 0 and epnp.planar == case["expect"]["planar"]
    if case["noisePx"] == 0:
        within(epnp.rotation, epnp.tvec, case["truth"], TOL["truth"], "EPnP vs truth")
    elif not case["expect"]["planar"]:  # OpenCV's EPnP has no planar mode
        per_px = TOL["opencvEpnpPerPx"]
        bound = {"rotationDeg": per_px["rotationDeg"] * case["noisePx"], "translationCm": per_px["translationCm"] * case["noisePx"]}
        within(epnp.rotation, epnp.tvec, case["opencv"]["epnp"], bound, "EPnP vs cv2 SOLVEPNP_EPNP")


@pytest.mark.parametrize("case", [c for c in CASES if c["noisePx"] == 0], ids=lambda c: c["name"])
def test_without_noise_the_truth_comes_back(case):
    res = solve_pnp(*inputs(case))
    within(res.rotation, res.tvec, case["truth"], TOL["truth"], "vs truth")
    assert res.reprojection_rms_px < 1e-5  # the inputs' 9-digit rounding
    assert np.allclose(head_angles_deg(res.rotation), case["truth"]["headAnglesDeg"], atol=1e-5)


# --- exact recovery beyond the vectors -----------------------------------------------------------

K = np.array([[700.0, 0.0, 320.0], [0.0, 705.0, 240.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("points", ["face", "flat face", "six non-coplanar", "four coplanar"])
def test_noise_free_poses_are_recovered_to_rounding(points):
    obj = {"face": face(), "flat face": face() * [1, 1, 0], "six non-coplanar": face()[[0, 4, 16, 20, 21, 26]], "four coplanar": np.array([[-5.0, -4, 0], [5, -4, 0], [5, 4, 0], [-4, 5, 0]])}[points]
    rng = np.random.default_rng(7)
    for _ in range(10):
        rotation = rotation_from_head_angles(rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-25, 25))
        tvec = np.array([rng.uniform(-5, 5), rng.uniform(-4, 4), rng.uniform(30, 80)])
        res = solve_pnp(obj, project(obj, rotation, tvec, K), K)
        assert rotation_difference_deg(res.rotation, rotation) < 1e-7
        assert np.linalg.norm(res.tvec - tvec) < 1e-7
        assert res.planar == (points in ("flat face", "four coplanar"))


def test_a_skewed_camera_is_honoured():
    skewed = K.copy()
    skewed[0, 1] = 3.5
    rotation, tvec = rotation_from_head_angles(15, -10, 5), np.array([2.0, -1.0, 50.0])
    cam = face() @ rotation.T + tvec
    img = (cam / cam[:, 2:]) @ skewed.T
    res = solve_pnp(face(), img[:, :2], skewed)
    assert rotation_difference_deg(res.rotation, rotation) < 1e-7 and np.linalg.norm(res.tvec - tvec) < 1e-7


# --- rotations and head angles -------------------------------------------------------------------

@pytest.mark.parametrize("rvec", [[1e-9, -2e-9, 3e-9], [0.1, -0.2, 0.3], [math.pi / 2, 0, 0], [1.5, -1.9, 1.2], [0, 0, math.pi], [math.pi - 1e-7, 0, 0]])
def test_rodrigues_matches_opencv_and_inverts_at_every_angle(rvec):
    rotation = rodrigues_to_rotation(rvec)
    np.testing.assert_allclose(rotation, cv2.Rodrigues(np.array(rvec, dtype=np.float64))[0], atol=1e-12)
    assert rotation_difference_deg(rodrigues_to_rotation(rotation_to_rodrigues(rotation)), rotation) < 1e-9


def test_head_angles_name_the_turn_seen_in_the_image():
    obj = face()
    indices = [i for i, _ in vectors_pnp.LANDMARKS]
    nose, right_eye, left_eye = (indices.index(i) for i in (1, 33, 263))
    tvec = np.array([0.0, 0.0, 50.0])
    frontal = project(obj, rotation_from_head_angles(0, 0, 0), tvec, K)
    assert frontal[left_eye, 0] > frontal[right_eye, 0]  # the face's own left is on image right
    assert np.allclose(rotation_from_head_angles(0, 0, 0), np.diag([1.0, -1.0, -1.0]))
    yawed = project(obj, rotation_from_head_angles(20, 0, 0), tvec, K)
    assert yawed[nose, 0] > frontal[nose, 0] + 10  # nose towards image +x
    pitched = project(obj, rotation_from_head_angles(0, 20, 0), tvec, K)
    assert pitched[nose, 1] > frontal[nose, 1] + 10  # nose down
    rolled = project(obj, rotation_from_head_angles(0, 0, 20), tvec, K)
    assert rolled[left_eye, 1] < rolled[right_eye, 1] - 10  # counter-clockwise: image-right eye goes up
    for angles in [(30, -20, 10), (-40, 40, -25), (0, 0, 0)]:
        assert np.allclose(head_angles_deg(rotation_from_head_angles(*angles)), angles, atol=1e-9)


# --- what it refuses -----------------------------------------------------------------------------

def test_bad_input_is_refused_with_the_reason():
    obj, img, _ = inputs(CASES[1])
    cases = [
        ((obj[:MIN_POINTS - 1], img[:MIN_POINTS - 1], K), f"at least {MIN_POINTS} points, got 3"),
        ((obj[:MIN_POINTS_NON_PLANAR - 1], img[:MIN_POINTS_NON_PLANAR - 1], K), f"a non-planar point set needs at least {MIN_POINTS_NON_PLANAR} points, got 5"),
        ((obj[:, :2], img, K), r"object_points must have shape \(N, 3\), got \(34, 2\)"),
        ((obj, img.ravel(), K), r"image_points must have shape \(N, 2\)"),
        ((obj[1:], img, K), "33 object points but 34 image points"),
        ((np.where(np.arange(obj.size).reshape(obj.shape) == 5, np.nan, obj), img, K), "object_points contain NaN"),
        ((obj, np.where(np.arange(img.size).reshape(img.shape) == 7, np.inf, img), K), "image_points contain NaN or infinite"),
        ((obj, img, K[:2]), r"camera_matrix must have shape \(3, 3\)"),
        ((obj, img, K * 2), r"camera_matrix must be \[\[fx, s, cx\]"),
        ((obj, img, np.diag([-700.0, 700.0, 1.0])), "focal lengths must be positive"),
        ((obj, img, np.where(np.eye(3) == 1, np.nan, K)), "camera_matrix contains NaN"),
        ((np.outer(np.arange(8.0), [1, 2, 3]), np.stack([np.arange(8.0), np.arange(8.0) ** 2], 1), K), "object points are collinear"),
        ((np.ones((8, 3)), np.stack([np.arange(8.0), np.arange(8.0) ** 2], 1), K), "object points all coincide"),
        ((obj, np.stack([np.arange(34.0), 2 * np.arange(34.0) + 1], 1), K), "image points are collinear"),
        ((obj, [[1, 2]] * 33 + [[1]], K), r"image_points must be an \(N, 2\) array of numbers"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError, match=message):
            solve_pnp(*args)
