"""Writes tests/vectors/pnp.v1.json: the shared reference of the head-pose PnP solve
(recognition/pose/pnp.py; web/src/rig/pnp.test.ts checks the TypeScript port), with OpenCV's
cv2.solvePnP answers (SOLVEPNP_ITERATIVE and SOLVEPNP_EPNP) on the same inputs.

Run ``python -m recognition.vectors_pnp`` from the repo root (``--check`` only compares).
Object points are a fixed subset of MediaPipe's canonical face mesh (LANDMARKS; read from
public/models/face_landmarker.task, positions in cm, x to the face's own left, y up, z out of the
face), posed by seeded random head angles (yaw and pitch within ±40°, roll ±25°, see
recognition.pose.head_angles_deg) 30–80 cm in front of a 640x480 pinhole camera (focal 500–900 px),
with Gaussian pixel noise of 0, 0.5 or 2 px; plus planar point sets (the same face flattened, and
tilted). Inputs (object points, camera, true pose, image points) are rounded to 9 significant digits
before use, outputs when written.

Layout: {format, version, generator, tolerance, landmarkIndices, landmarkNames, cases: [{name,
noisePx, camera: [9] (row-major K), objectPoints: [N][3], imagePoints: [N][2], truth: {rvec, tvec,
headAnglesDeg}, opencv: {iterative: {rvec, tvec}, epnp: {rvec, tvec}}, expect: {rvec, tvec,
rotation: [9], reprojectionRmsPx, iterations, planar, headAnglesDeg, epnp: {rvec, tvec,
reprojectionRmsPx}}}]}. headAnglesDeg is [yaw, pitch, roll].

Tolerance (rotations compare as the angle of R_a^T R_b, since a Rodrigues vector near 180° — where
every head pose in OpenCV's frame is — can flip; translations as the distance in cm):
- port: a port against `expect` (and `expect.epnp`), also |Δ reprojectionRmsPx| and |Δ headAnglesDeg|.
- truth: `expect` against `truth` when noisePx is 0.
- opencvIterative: `expect` against `opencv.iterative`. Both minimise the same pixel error; OpenCV's
  Levenberg–Marquardt stops earlier (its error is never lower than ours), which is the difference.
- opencvEpnpPerPx: `expect.epnp` against `opencv.epnp` on non-planar cases, times noisePx (with
  noise the two EPnPs pick and polish their betas differently; `truth` applies when noisePx is 0).
  OpenCV's EPnP has no planar mode, so on planar cases its answer is recorded but not compared.
- `iterations` is informational: a port may stop an iteration or two earlier or later.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from common.canonical_mesh import read_canonical_mesh

from .pose.pnp import head_angles_deg, rodrigues_to_rotation, rotation_from_head_angles, rotation_to_rodrigues, solve_epnp, solve_pnp
from .vectors_file import render, vectors_main

FORMAT = "mimic.pnp-vectors"
VERSION = 1
GENERATOR = "python -m recognition.vectors_pnp"
ROOT = Path(__file__).resolve().parent.parent
OUTPUT = ROOT / "tests" / "vectors" / "pnp.v1.json"
BUNDLE = ROOT / "public" / "models" / "face_landmarker.task"
TOLERANCE = {
    "port": {"rotationDeg": 1e-6, "translationCm": 1e-6, "rmsPx": 1e-6, "headAnglesDeg": 1e-6},
    "truth": {"rotationDeg": 1e-5, "translationCm": 1e-5},
    "opencvIterative": {"rotationDeg": 0.01, "translationCm": 0.01},
    "opencvEpnpPerPx": {"rotationDeg": 1.5, "translationCm": 0.75},
}
# Mesh vertex, what it is ("right"/"left" are the person's own). Seed 002 §4.2 names eye extremes,
# nose sides, mouth extremes and eye centres; the iris is not in the 468-vertex canonical mesh, so
# brows, nose bridge and tip, chin and jaw stand in: rigid-ish points spread in depth.
LANDMARKS = [
    (33, "right eye outer corner"), (133, "right eye inner corner"), (159, "right upper eyelid"), (145, "right lower eyelid"),
    (263, "left eye outer corner"), (362, "left eye inner corner"), (386, "left upper eyelid"), (374, "left lower eyelid"),
    (70, "right brow outer"), (105, "right brow middle"), (107, "right brow inner"),
    (300, "left brow outer"), (334, "left brow middle"), (336, "left brow inner"),
    (168, "nose bridge top"), (6, "nose bridge"), (1, "nose tip"), (2, "below the nose tip"), (98, "right nose wing"), (327, "left nose wing"),
    (61, "right mouth corner"), (291, "left mouth corner"), (0, "upper lip top"), (17, "lower lip bottom"), (13, "upper lip inner"), (14, "lower lip inner"),
    (152, "chin bottom"), (199, "chin front"),
    (234, "right face edge"), (454, "left face edge"), (172, "right jaw"), (397, "left jaw"), (136, "right jaw lower"), (365, "left jaw lower"),
]
SIX = [33, 263, 1, 61, 291, 152]  # the classic six-point head model: eye corners, nose tip, mouth corners, chin
IMAGE_SIZE_PX = (640, 480)


def r9(v: float) -> float:
    return float(f"{v:.9g}")


def _r9s(values) -> list:
    a = np.asarray(values, dtype=np.float64)
    return [_r9s(row) for row in a] if a.ndim > 1 else [r9(float(v)) for v in a]


def face_points() -> np.ndarray:
    """LANDMARKS' canonical positions in cm, rounded as every input is."""
    mesh = np.asarray(read_canonical_mesh(BUNDLE).positions_cm, dtype=np.float64).reshape(-1, 3)
    return np.array(_r9s(mesh[[i for i, _ in LANDMARKS]]))


def _planar(points: np.ndarray, tilted: bool) -> np.ndarray:
    """The face flattened onto z = 0, or onto a plane at an angle to every axis."""
    flat = points * [1.0, 1.0, 0.0]
    if not tilted:
        return flat
    tilt = rodrigues_to_rotation([math.radians(30), math.radians(20), math.radians(10)])
    return np.array(_r9s(flat @ tilt.T + [1.0, -2.0, 3.0]))


def _pose(x: np.ndarray) -> dict[str, Any]:
    return {"rvec": _r9s(x[:3]), "tvec": _r9s(x[3:])}


def _opencv(obj: np.ndarray, img: np.ndarray, k: np.ndarray, flag: int) -> dict[str, Any]:
    ok, rvec, tvec = cv2.solvePnP(obj, img, k, None, flags=flag)
    if not ok:
        raise RuntimeError("cv2.solvePnP failed on a generated case")
    return _pose(np.concatenate([rvec.ravel(), tvec.ravel()]))


def _case(name: str, seed: int, points: np.ndarray, noise_px: float, *, distance_cm=(30.0, 80.0), angles=None) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    yaw, pitch, roll = angles if angles is not None else (rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-25, 25))
    rvec = np.array(_r9s(rotation_to_rodrigues(rotation_from_head_angles(yaw, pitch, roll))))
    fx = r9(rng.uniform(500, 900))
    camera = np.array([[fx, 0.0, r9(IMAGE_SIZE_PX[0] / 2 + rng.uniform(-10, 10))], [0.0, r9(fx * rng.uniform(0.98, 1.02)), r9(IMAGE_SIZE_PX[1] / 2 + rng.uniform(-10, 10))], [0.0, 0.0, 1.0]])
    for _ in range(1000):  # off-centre, but with every point inside the frame (margin for the noise)
        z = rng.uniform(*distance_cm)
        tvec = np.array([r9(rng.uniform(-0.15, 0.15) * z), r9(rng.uniform(-0.1, 0.1) * z), r9(z)])
        cam = points @ rodrigues_to_rotation(rvec).T + tvec
        x, y = cam[:, 0] / cam[:, 2], cam[:, 1] / cam[:, 2]
        img = np.stack([camera[0, 0] * x + camera[0, 2], camera[1, 1] * y + camera[1, 2]], 1)
        if np.all((img >= 10) & (img <= np.array(IMAGE_SIZE_PX) - 10)):
            break
    else:
        raise RuntimeError(f"case {name!r}: no translation keeps the face in the frame")
    if noise_px:
        img = img + rng.normal(0.0, noise_px, img.shape)
    img = np.array(_r9s(img))
    res = solve_pnp(points, img, camera)
    epnp = solve_epnp(points, img, camera)
    return {
        "name": name,
        "noisePx": noise_px,
        "camera": _r9s(camera.ravel()),
        "objectPoints": _r9s(points),
        "imagePoints": _r9s(img),
        "truth": {"rvec": _r9s(rvec), "tvec": _r9s(tvec), "headAnglesDeg": _r9s(head_angles_deg(rodrigues_to_rotation(rvec)))},
        "opencv": {"iterative": _opencv(points, img, camera, cv2.SOLVEPNP_ITERATIVE), "epnp": _opencv(points, img, camera, cv2.SOLVEPNP_EPNP)},
        "expect": {
            "rvec": _r9s(res.rvec),
            "tvec": _r9s(res.tvec),
            "rotation": _r9s(res.rotation.ravel()),
            "reprojectionRmsPx": r9(res.reprojection_rms_px),
            "iterations": res.iterations,
            "planar": res.planar,
            "headAnglesDeg": _r9s(head_angles_deg(res.rotation)),
            "epnp": {"rvec": _r9s(epnp.rvec), "tvec": _r9s(epnp.tvec), "reprojectionRmsPx": r9(epnp.reprojection_rms_px)},
        },
    }


def build_vectors() -> dict[str, Any]:
    face = face_points()
    six = face[[[i for i, _ in LANDMARKS].index(v) for v in SIX]]
    cases = [_case("frontal, no noise (a 180° rotation in OpenCV's frame)", 1, face, 0.0, angles=(0.0, 0.0, 0.0))]
    seed = 10
    for noise in (0.0, 0.5, 2.0):
        for i in range(5):
            cases.append(_case(f"face, {noise:g} px noise, #{i + 1}", seed, face, noise))
            seed += 1
    cases += [
        _case("six points, 0.5 px noise", 30, six, 0.5),
        _case("flattened face (planar), no noise", 40, _planar(face, False), 0.0),
        _case("flattened face (planar), 0.5 px noise", 41, _planar(face, False), 0.5),
        _case("tilted plane, no noise", 42, _planar(face, True), 0.0),
        _case("tilted plane, 0.5 px noise, close", 43, _planar(face, True), 0.5, distance_cm=(30.0, 35.0)),
    ]
    return {
        "format": FORMAT,
        "version": VERSION,
        "generator": GENERATOR,
        "tolerance": TOLERANCE,
        "landmarkIndices": [i for i, _ in LANDMARKS],
        "landmarkNames": [n for _, n in LANDMARKS],
        "cases": cases,
    }


def main(argv: list[str] | None = None) -> int:
    return vectors_main(argv, generator=GENERATOR, output=OUTPUT, build=build_vectors, description=__doc__.split("\n")[0])


if __name__ == "__main__":
    sys.exit(main())
