"""The landmark model (seed 003, FIG. 8 and 11): normalised 2D landmarks → expression code.

Normalisation factors out image translation and scale: the nose tip (MediaPipe landmark 1) goes to
the origin and the nose length |landmark 1 − landmark 168| becomes 1. Input convention: the 468
mesh landmarks as (x, y) with y **up** and x towards the performer's left (the canonical mesh's
frame). MediaPipe's image landmarks of an unmirrored image already have x towards the performer's
left but y down: pass ``y_down=True``, after multiplying normalised x by the image width and y by
its height so both axes have the same unit.

Training (``train_landmark_model``) keeps the face model's identity encoder and decoder frozen and
supervises on the expression code — the trained expression encoder's μ for the ground-truth
blendweights — and on the geometry decoded from the predicted code with the identity's code.
Landmarks are the training meshes projected orthographically after a random head rotation (up to
``cfg.landmark_max_rotation_deg`` about each axis) plus Gaussian noise, so the model does not
depend on a perfectly frontal face.
"""

from __future__ import annotations

import math
import time

import numpy as np
import torch
from torch import nn

from .config import VAEConfig
from .model import FaceModel, ResBlock
from .topology import NOSE_BRIDGE, NOSE_TIP

N_LANDMARKS = 468


def normalize_landmarks(points, y_down: bool = False):
    """(…, 468, 2) landmarks → same shape, nose tip at (0, 0), nose length 1 (numpy or torch)."""
    is_torch = isinstance(points, torch.Tensor)
    p = points.clone() if is_torch else np.array(points, dtype=np.float64)
    if y_down:
        p[..., 1] = -p[..., 1]
    tip = p[..., NOSE_TIP : NOSE_TIP + 1, :]
    p = p - tip
    bridge = p[..., NOSE_BRIDGE : NOSE_BRIDGE + 1, :]
    length = (bridge.pow(2).sum(-1, keepdim=True).sqrt() if is_torch
              else np.sqrt((bridge ** 2).sum(-1, keepdims=True)))
    return p / (length + 1e-9)


class LandmarkModel(nn.Module):
    """(B, 468·2) normalised landmarks → (B, n_exp) expression code."""

    def __init__(self, cfg: VAEConfig, n_landmarks: int = N_LANDMARKS):
        super().__init__()
        h, s = cfg.landmark_hidden, cfg.leaky_slope
        self.n_landmarks = n_landmarks
        self.inp = nn.Sequential(nn.Linear(2 * n_landmarks, h), nn.LeakyReLU(s))
        self.blocks = nn.Sequential(*[ResBlock(h, s) for _ in range(cfg.landmark_blocks)])
        self.out = nn.Linear(h, cfg.n_exp)
        self.register_buffer("in_mean", torch.zeros(2 * n_landmarks))
        self.register_buffer("in_std", torch.ones(2 * n_landmarks))

    def forward(self, landmarks: torch.Tensor) -> torch.Tensor:
        x = (landmarks.reshape(landmarks.shape[0], -1) - self.in_mean) / self.in_std
        return self.out(self.blocks(self.inp(x)))


def random_rotations(n: int, max_deg: float, gen: torch.Generator) -> torch.Tensor:
    """(n, 3, 3) rotations with yaw, pitch and roll uniform in ±max_deg."""
    if max_deg <= 0:
        return torch.eye(3).expand(n, 3, 3).clone()
    a = (torch.rand(n, 3, generator=gen) * 2 - 1) * math.radians(max_deg)
    cx, sx = torch.cos(a[:, 0]), torch.sin(a[:, 0])
    cy, sy = torch.cos(a[:, 1]), torch.sin(a[:, 1])
    cz, sz = torch.cos(a[:, 2]), torch.sin(a[:, 2])
    one, zero = torch.ones(n), torch.zeros(n)
    rx = torch.stack([one, zero, zero, zero, cx, -sx, zero, sx, cx], -1).reshape(n, 3, 3)
    ry = torch.stack([cy, zero, sy, zero, one, zero, -sy, zero, cy], -1).reshape(n, 3, 3)
    rz = torch.stack([cz, -sz, zero, sz, cz, zero, zero, zero, one], -1).reshape(n, 3, 3)
    return rz @ ry @ rx


def project(meshes: torch.Tensor, rot: torch.Tensor | None = None) -> torch.Tensor:
    """(B, V, 3) meshes → (B, V, 2) orthographic (x, y) after an optional rotation about the centroid."""
    if rot is not None:
        c = meshes.mean(dim=1, keepdim=True)
        meshes = (meshes - c) @ rot.transpose(1, 2) + c
    return meshes[..., :2]


def landmark_inputs(meshes: torch.Tensor, cfg: VAEConfig | None = None, gen: torch.Generator | None = None,
                    augment: bool = False) -> torch.Tensor:
    """Meshes → normalised landmark vectors (B, 936); with ``augment``, random rotation and noise."""
    rot = random_rotations(meshes.shape[0], cfg.landmark_max_rotation_deg, gen) if augment else None
    lm = normalize_landmarks(project(meshes[:, :N_LANDMARKS].float(), rot))
    if augment and cfg.landmark_noise > 0:
        lm = lm + torch.randn(lm.shape, generator=gen) * cfg.landmark_noise
    return lm.reshape(lm.shape[0], -1)


def train_landmark_model(face: FaceModel, cfg: VAEConfig, neutrals: torch.Tensor, identity: torch.Tensor,
                         weights: torch.Tensor, meshes: torch.Tensor, log=print) -> tuple[LandmarkModel, list[dict]]:
    """Fit the landmark → code mapping with the face model frozen (see the module docstring)."""
    gen = torch.Generator().manual_seed(cfg.seed + 17)
    face.eval()
    for p in face.parameters():
        p.requires_grad_(False)
    n = meshes.shape[0]
    with torch.no_grad():
        id_disp = neutrals.reshape(neutrals.shape[0], -1) - face.reference
        z_id_all = face.encode_identity(id_disp)[0]
        code_target = face.encode_expression(weights)[0]
        ref_lm = landmark_inputs(meshes)
    model = LandmarkModel(cfg)
    with torch.no_grad():
        model.in_mean.copy_(ref_lm.mean(0))
        model.in_std.copy_(ref_lm.std(0).clamp_min(1e-3))
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    target_geom = meshes.reshape(n, -1) - face.reference
    history = []
    t0 = time.time()
    for epoch in range(1, cfg.landmark_epochs + 1):
        perm = torch.randperm(n, generator=gen)
        tot = {"code": 0.0, "geom": 0.0}
        for s in range(0, n, cfg.batch_size):
            idx = perm[s : s + cfg.batch_size]
            x = landmark_inputs(meshes[idx], cfg, gen, augment=True)
            code = model(x)
            geom = face.decode(z_id_all[identity[idx]], code)
            l_code = (code - code_target[idx]).abs().mean()
            l_geom = (geom - target_geom[idx]).abs().mean()
            loss = cfg.landmark_code_weight * l_code + cfg.landmark_geom_weight * l_geom
            opt.zero_grad()
            loss.backward()
            opt.step()
            tot["code"] += l_code.item() * len(idx)
            tot["geom"] += l_geom.item() * len(idx)
        rec = {"epoch": epoch, "code_l1": tot["code"] / n, "geom_l1_mm": 10 * tot["geom"] / n,
               "seconds": round(time.time() - t0, 1)}
        history.append(rec)
        if epoch == 1 or epoch % max(1, cfg.landmark_epochs // 10) == 0 or epoch == cfg.landmark_epochs:
            log(f"  landmarks epoch {epoch:4d}/{cfg.landmark_epochs}  code L1 {rec['code_l1']:.4f}  "
                f"geometry L1 {rec['geom_l1_mm']:.3f} mm  ({rec['seconds']:.0f} s)")
    for p in face.parameters():
        p.requires_grad_(True)
    model.eval()
    return model, history


@torch.no_grad()
def predict_from_landmarks(face: FaceModel, lm_model: LandmarkModel, neutrals: torch.Tensor,
                           landmarks: torch.Tensor) -> torch.Tensor:
    """(B, V, 3) neutrals + (B, 936) normalised landmarks → (B, V, 3) meshes."""
    b = neutrals.shape[0]
    z_id = face.encode_identity(neutrals.reshape(b, -1) - face.reference)[0]
    return (face.decode(z_id, lm_model(landmarks)) + face.reference).reshape(b, -1, 3)
