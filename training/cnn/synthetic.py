"""The generated smoke dataset: the astronaut's normalised crop warped into the seven expressions.

No MediaPipe, video or cache is needed: tests/vectors/astronaut_landmarks.json holds the fixture
performance's frame 0 (MediaPipe landmarks + the 100 x 100 grey crop). The crop's landmarks are
mapped into crop px (recognition.features.normalize_face), and the crop is warped piecewise-affinely
(training.fixtures.warp.MeshWarper, at 2x resolution) by blends of the fixture's expression
displacement fields (training.fixtures.expressions), one recipe per canonical class. Each sample
gets a random intensity, a little of the other fields, a small similarity jitter (roll, scale,
shift), brightness / contrast changes and pixel noise. Same arguments, same images.

It is a smoke set: one face, and recipes that only approximate the canonical expressions (e.g.
fear = raised brows + slightly open mouth + corners down). It shows that the pipeline learns and
exports; it says nothing about accuracy on real faces.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

import cv2
import numpy as np

from .labels import CANONICAL_LABELS

ROOT = Path(__file__).resolve().parents[2]
RECORDING = ROOT / "tests" / "vectors" / "astronaut_landmarks.json"
UPSAMPLE = 2  # warp at 200 x 200, then area-downsample to 100 x 100
RING_POINTS = 24

#: Blend weights of the fixture's fields per canonical class (negative smile = mouth corners down).
RECIPES: dict[str, dict[str, float]] = {
    "anger": {"brows_down": 1.0, "smile": -0.6},
    "disgust": {"brows_down": 0.5, "mouth_right": 0.6, "smile": -0.3},
    "fear": {"brows_up": 0.9, "jaw_open": 0.35, "smile": -0.5},
    "joy": {"smile": 1.2},
    "neutral": {},
    "sadness": {"smile": -1.5, "brows_up": 0.3},
    "surprise": {"brows_up": 1.0, "jaw_open": 0.9},
}


@lru_cache(maxsize=1)
def _rig():
    """Crop, control points (crop px, x UPSAMPLE), fields and triangles; built once per process."""
    from scipy.spatial import Delaunay

    from recognition.features import normalize_face
    from recognition.vectors_features import crop_from_b64
    from training.fixtures import expressions, face

    rec = json.loads(RECORDING.read_text())
    crop = crop_from_b64(rec["crop_grey_b64"])
    frame = normalize_face(np.asarray(rec["landmarks_normalized"]), rec["image_width_px"], rec["image_height_px"])
    lm = frame.landmarks_crop_px[:, :2] * UPSAMPLE  # all 478 (iris centres are used by FaceFrame)
    big = cv2.resize(crop, None, fx=UPSAMPLE, fy=UPSAMPLE, interpolation=cv2.INTER_CUBIC)
    mesh = lm[:face.MESH_POINTS]
    oval = mesh[face.FACE_OVAL]
    centre = 0.5 * (oval.min(axis=0) + oval.max(axis=0))
    half = 0.5 * (oval.max(axis=0) - oval.min(axis=0))
    ang = np.linspace(0, 2 * np.pi, RING_POINTS, endpoint=False)
    circle = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    # One ring round the face that stays put (the warp fades into the still background) and one
    # at the image corners so every pixel is inside the triangulation.
    ring = centre + circle * half * 1.3
    s = 100 * UPSAMPLE
    corners = np.array([[-1, -1], [s + 1, -1], [-1, s + 1], [s + 1, s + 1]], dtype=np.float64)
    points = np.concatenate([mesh, ring, corners])
    ff = expressions.FaceFrame(lm)
    fields = expressions.displacement_fields(ff, points, len(mesh))
    for f in fields.values():
        f[len(mesh):] = 0.0
    tris = Delaunay(points).simplices.astype(np.int32)
    from training.fixtures.warp import MeshWarper

    warper = MeshWarper(points, tris, (s, s))
    inner_lips = face.LIPS_INNER_UPPER + face.LIPS_INNER_LOWER[1:-1]
    return big, points, fields, warper, inner_lips


def render(weights: dict[str, float]) -> np.ndarray:
    """The 100 x 100 uint8 grey crop with the given field blend (name -> intensity), no jitter."""
    big, points, fields, warper, inner_lips = _rig()
    pts = points.copy()
    for name, w in weights.items():
        if w:
            pts += w * fields[name]
    out = warper.warp(big, pts)
    # Parted lips show a dark mouth cavity, fading in from jaw_open 0.15 (the rest pose already
    # shows teeth, which a slightly open jaw keeps).
    dark = float(np.clip((weights.get("jaw_open", 0.0) - 0.15) / 0.4, 0.0, 1.0))
    if dark > 0:
        mask = np.zeros(out.shape, np.uint8)
        cv2.fillPoly(mask, [np.round(pts[inner_lips] * 16).astype(np.int32)], 255, lineType=cv2.LINE_AA, shift=4)
        a = dark * mask.astype(np.float32) / 255.0
        out = np.clip(out * (1 - a) + 30.0 * a + 0.5, 0, 255).astype(np.uint8)
    return cv2.resize(out, (100, 100), interpolation=cv2.INTER_AREA)


def _jitter(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    roll = rng.uniform(-6, 6)
    scale = rng.uniform(0.95, 1.05)
    tx, ty = rng.uniform(-3, 3, size=2)
    m = cv2.getRotationMatrix2D((49.5, 49.5), roll, scale)
    m[:, 2] += (tx, ty)
    out = cv2.warpAffine(img, m, (100, 100), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE).astype(np.float32)
    out = (out - 128.0) * rng.uniform(0.8, 1.2) + 128.0 + rng.uniform(-20, 20)
    out += rng.normal(0.0, 3.0, size=out.shape)
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)


def make_synthetic(n_per_class: int = 40, seed: int = 0, size: int = 100):
    """A FaceDataset of 7 * n_per_class generated crops, balanced, in a seeded shuffled order.

    `groups` cycle over 10 pseudo-subjects so that a group split has every class everywhere.
    """
    from .datasets import FaceDataset, resize_square

    rng = np.random.default_rng(seed)
    names = ("jaw_open", "smile", "brows_up", "brows_down", "mouth_left", "mouth_right")
    images, labels = [], []
    for c, label in enumerate(CANONICAL_LABELS):
        for _ in range(n_per_class):
            k = rng.uniform(0.6, 1.2)
            w = {n: k * v for n, v in RECIPES[label].items()}
            for n in names:  # a little of everything, so classes are not single points
                w[n] = w.get(n, 0.0) + rng.normal(0.0, 0.08)
            w["jaw_open"] = max(w["jaw_open"], 0.0)
            images.append(_jitter(render(w), rng))
            labels.append(c)
    order = rng.permutation(len(images))
    imgs = np.stack(images)[order]
    if size != 100:
        imgs = np.stack([resize_square(i, size) for i in imgs])
    return FaceDataset(images=imgs, labels=np.asarray(labels, dtype=np.int64)[order],
                       groups=np.asarray([f"synthetic{i % 10}" for i in range(len(order))]),
                       source=f"synthetic(n_per_class={n_per_class}, seed={seed})")
