"""Recorded face data: one FaceLandmarker frame → the 468 mesh vertices in the canonical face frame.

This is the reference of what the browser uploads per frame ("record face data", common/face_data.py)
and what the identity encoder gets for a performer's neutral; the TypeScript port must agree with
it on ``tests/vectors/face_capture.v1.json`` (``python -m training.vae.vectors``).

Method — a similarity Procrustes fit on the stable vertices, onto the canonical mesh:

1. image points: p_i = (x_i·w, −y_i·h, −z_i·w) for the first 468 landmarks (normalised x, y, z;
   MediaPipe's z is in x's scale, smaller = nearer). The sign flips make the axes the canonical
   frame's: x towards the performer's left (image right, for an unmirrored image), y up, z towards
   the camera — a proper rotation, not a reflection.
2. fit s, R, t minimising Σ_k |s·R·p_k + t − c_k|² over the 25 vertices that expressions barely
   move (``blendweights.STABLE_VERTICES``: forehead, nose bridge, temples), c = MediaPipe's
   canonical mesh (cm): with p̄, c̄ their means, H = Σ (p_k − p̄)(c_k − c̄)ᵀ = U·S·Vᵀ,
   d = sign det(V·Uᵀ), D = diag(1, 1, d), R = V·D·Uᵀ, s = tr(S·D) / Σ |p_k − p̄|², t = c̄ − s·R·p̄
   (Umeyama 1991; R is also the rotation of H's polar decomposition, R = Hᵀ(H·Hᵀ)^(−1/2) when d = 1).
3. vertices v_i = s·R·p_i + t for all 468.

Why not undo the matrix's rotation instead: the facial transformation matrix is MediaPipe's pose
of a *perspective* reconstruction (a 63° camera it assumes), while the landmarks are image-space
points; for a face away from the image centre the two disagree by the viewing angle (7–9° for the test
photo's face), which a matrix-based conversion leaves in every vertex. Fitting
in the landmarks' own space needs no camera model. Measured on MediaPipe's output for one photo
placed five ways in an image (tests/vectors/face_capture_frames.json): mean distance of the stable
vertices to the canonical mesh 3.9–4.2 mm (matrix rotation + depth scale: 7.4–9.5 mm); spread of
the same face between placements 1.2–2.1 mm (matrix: 0.9–3.7 mm; the rest is landmark noise).
Scale: MediaPipe's own metric depth assumes a canonical-sized face, so the absolute head size is
not observable from one camera either way; here every face is scaled to the canonical mesh on the
stable vertices, and identity is the shape, not the size.

The matrix is still used, as a check: ``matrix_angle_deg`` is the angle between R and the
inverse of the matrix's rotation; together with ``stable_rms_cm`` (the fit's residual) it lets a
client drop tracking glitches (``usable``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .blendweights import STABLE_VERTICES

VERTEX_COUNT = 468
# A frame whose stable vertices sit further than this (RMS) from the canonical mesh after the fit is
# not a face the model can use (measured: a real face 0.4–0.5 cm; a glitch or a profile view more).
MAX_STABLE_RMS_CM = 1.0
# Perspective makes R and the matrix differ by the viewing angle (7–9° measured); more than this is
# a wrong fit (e.g. landmarks of another face than the matrix's).
MAX_MATRIX_ANGLE_DEG = 45.0
ROOT = Path(__file__).resolve().parents[2]
FRAMES_PATH = ROOT / "tests" / "vectors" / "face_capture_frames.json"


class CaptureError(ValueError):
    """A frame cannot be converted; the message says what is missing or wrong."""


@dataclass(frozen=True)
class CaptureResult:
    """One converted frame."""

    vertices: np.ndarray  # (468, 3) cm, canonical frame
    scale: float  # s: cm per image pixel
    rotation: np.ndarray  # (3, 3) R
    translation: np.ndarray  # (3,) t, cm
    stable_rms_cm: float  # RMS distance of the stable vertices to the canonical mesh after the fit
    matrix_angle_deg: float  # angle between R and the matrix's rotation inverted

    @property
    def usable(self) -> bool:
        """Whether a client should keep this frame (both checks within their limits)."""
        return self.stable_rms_cm <= MAX_STABLE_RMS_CM and self.matrix_angle_deg <= MAX_MATRIX_ANGLE_DEG


def image_points(landmarks_norm, width: float, height: float) -> np.ndarray:
    """(≥468, 3) normalised landmarks → (468, 3) image points in pixels, canonical axes (step 1)."""
    lm = np.asarray(landmarks_norm, dtype=np.float64)
    if lm.ndim != 2 or lm.shape[0] < VERTEX_COUNT or lm.shape[1] != 3:
        raise CaptureError(f"a frame needs at least {VERTEX_COUNT} landmarks of [x, y, z], got shape {lm.shape}")
    if not (width > 0 and height > 0):
        raise CaptureError(f"the frame size {width} x {height} px is not usable")
    if not np.all(np.isfinite(lm[:VERTEX_COUNT])):
        raise CaptureError("landmarks must be finite numbers")
    return lm[:VERTEX_COUNT] * np.array([width, -height, -width])


def similarity_fit(points: np.ndarray, target: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """s, R, t minimising Σ |s·R·p + t − c|² (Umeyama; no reflection) for matching (N, 3) point sets."""
    mp_, mc = points.mean(axis=0), target.mean(axis=0)
    p, c = points - mp_, target - mc
    u, sv, vt = np.linalg.svd(p.T @ c)
    d = 1.0 if np.linalg.det(vt.T @ u.T) >= 0 else -1.0
    dm = np.array([1.0, 1.0, d])
    r = vt.T @ np.diag(dm) @ u.T
    var = float((p ** 2).sum())
    if var <= 1e-12:
        raise CaptureError("the stable landmarks coincide: no face to fit")
    s = float((sv * dm).sum() / var)
    return s, r, mc - s * r @ mp_


def matrix_rotation(matrix) -> np.ndarray:
    """The rotation of a 4 × 4 facial transformation matrix (row-major maths: camera = M·[p, 1])."""
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise CaptureError("the facial transformation matrix must be 4 x 4 finite numbers")
    cols = np.linalg.norm(m[:3, :3], axis=0)
    if np.any(cols < 1e-9):
        raise CaptureError("the facial transformation matrix has no usable rotation")
    return m[:3, :3] / cols


def canonical_space_vertices(landmarks_norm, width: float, height: float, matrix,
                             canonical: np.ndarray | None = None) -> CaptureResult:
    """One frame → canonical-frame vertices with rigid head motion removed (see the module docstring).

    ``landmarks_norm``: FaceLandmarker's ≥468 normalised [x, y, z] of an unmirrored image;
    ``width``/``height``: the image size in pixels; ``matrix``: its facial transformation matrix as a
    4 × 4 array (the browser's ``Matrix.data`` is column-major: ``np.reshape(data, (4, 4)).T``).
    """
    if canonical is None:
        from .topology import load_topology

        canonical = load_topology().vertices
    p = image_points(landmarks_norm, width, height)
    rm = matrix_rotation(matrix)
    s, r, t = similarity_fit(p[STABLE_VERTICES], canonical[STABLE_VERTICES])
    v = s * p @ r.T + t
    rms = float(np.sqrt(((v[STABLE_VERTICES] - canonical[STABLE_VERTICES]) ** 2).sum(axis=1).mean()))
    # R maps the image to the canonical frame, the matrix the canonical frame to the camera: R·Rm ≈ I.
    cos = (np.trace(r @ rm) - 1.0) / 2.0
    angle = math.degrees(math.acos(min(1.0, max(-1.0, cos))))
    return CaptureResult(v, s, r, t, rms, angle)


def record_frames(out: Path = FRAMES_PATH) -> None:
    """One-off: run MediaPipe on a photo placed several ways and store landmarks + matrices (vectors' input)."""
    import cv2
    import mediapipe as mp
    import skimage.data
    from mediapipe.tasks.python import BaseOptions, vision

    model = ROOT / "public" / "models" / "face_landmarker.task"
    opts = vision.FaceLandmarkerOptions(base_options=BaseOptions(model_asset_path=str(model)),
                                        output_face_blendshapes=True, output_facial_transformation_matrixes=True,
                                        running_mode=vision.RunningMode.IMAGE, num_faces=1)
    photo = skimage.data.astronaut()
    # (name, canvas w, h, in-plane angle °, scale, face-photo centre x, y); None: the photo as is.
    placements = [("photo", None), ("roll15", (640, 480, 15, 0.9, 320, 240)),
                  ("low_left", (640, 480, 0, 0.85, 250, 300)),
                  ("wide_canvas", (800, 600, 5, 1.0, 400, 330)), ("close", (640, 480, 0, 1.2, 320, 300))]
    frames = []
    with vision.FaceLandmarker.create_from_options(opts) as landmarker:
        for name, place in placements:
            img = photo
            if place is not None:
                w_, h_, ang, sc, cx, cy = place
                m = cv2.getRotationMatrix2D((photo.shape[1] / 2, photo.shape[0] / 2), ang, sc)
                m[0, 2] += cx - photo.shape[1] / 2
                m[1, 2] += cy - photo.shape[0] / 2
                img = cv2.warpAffine(photo, m, (w_, h_), borderMode=cv2.BORDER_REPLICATE)
            res = landmarker.detect(mp.Image(image_format=mp.ImageFormat.SRGB, data=np.ascontiguousarray(img)))
            if not res.face_landmarks:
                raise SystemExit(f"MediaPipe found no face in placement {name}")
            frames.append({
                "name": name, "image_width_px": int(img.shape[1]), "image_height_px": int(img.shape[0]),
                "landmarks_normalized": [[float(p.x), float(p.y), float(p.z)] for p in res.face_landmarks[0]],
                "matrix_column_major": [float(x) for x in np.asarray(res.facial_transformation_matrixes[0]).T.ravel()],
                "blendshapes": [float(c.score) for c in sorted(res.face_blendshapes[0], key=lambda c: c.index)],
            })
    doc = {"format": "mimic.face-capture-frames", "version": 1,
           "source": "scikit-image data.astronaut() placed as listed, MediaPipe FaceLandmarker (face_landmarker.task)",
           "recorder": "python -m training.vae.capture --record", "frames": frames}
    out.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    import sys

    if sys.argv[1:] == ["--record"]:
        record_frames()
    else:
        print("usage: python -m training.vae.capture --record"
              "   (one-off: re-record tests/vectors/face_capture_frames.json)")
