"""The face model of the source document (seed 003, FIG. 2): two VAE encoders and a joint decoder.

    μ_id,  σ_id  = E_id(neutral − reference)          identity encoder (FC + residual blocks)
    μ_exp, σ_exp = E_exp(blendweights)                expression encoder (FC + residual blocks, leaky ReLU)
    z = N(μ, σ) in training (re-parameterisation), z = μ at inference
    d = D([z_id, z_exp])                              per-vertex displacements from the reference mesh

Inputs and outputs are in centimetres; the model carries the reference mesh and the scale factors
it normalises with as buffers, so the state dict (and the ONNX export) is self-contained.
"""

from __future__ import annotations

import torch
from torch import nn

from common.blendshapes import BLENDSHAPE_COUNT, NEUTRAL_INDEX

from .config import VAEConfig


class ResBlock(nn.Module):
    """x → leaky(x + W2 · leaky(W1 · x)); W2 starts small so each block starts near identity."""

    def __init__(self, dim: int, slope: float):
        super().__init__()
        self.fc1 = nn.Linear(dim, dim)
        self.fc2 = nn.Linear(dim, dim)
        self.act = nn.LeakyReLU(slope)
        with torch.no_grad():
            self.fc2.weight.mul_(0.1)
            self.fc2.bias.zero_()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.act(x + self.fc2(self.act(self.fc1(x))))


class VAEEncoder(nn.Module):
    """Input → width (= code size) → residual blocks → (μ, log σ²)."""

    def __init__(self, n_in: int, n_code: int, blocks: int, slope: float):
        super().__init__()
        self.inp = nn.Sequential(nn.Linear(n_in, n_code), nn.LeakyReLU(slope))
        self.blocks = nn.Sequential(*[ResBlock(n_code, slope) for _ in range(blocks)])
        self.mu = nn.Linear(n_code, n_code)
        self.logvar = nn.Linear(n_code, n_code)
        with torch.no_grad():
            self.logvar.weight.mul_(0.01)
            self.logvar.bias.fill_(-6.0)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        h = self.blocks(self.inp(x))
        return self.mu(h), self.logvar(h).clamp(-20.0, 5.0)


class Decoder(nn.Module):
    def __init__(self, n_in: int, n_out: int, hidden: tuple[int, ...], blocks: int, slope: float):
        super().__init__()
        layers: list[nn.Module] = []
        prev = n_in
        for width in hidden:
            layers += [nn.Linear(prev, width), nn.LeakyReLU(slope)]
            layers += [ResBlock(width, slope) for _ in range(blocks)]
            prev = width
        self.body = nn.Sequential(*layers)
        self.out = nn.Linear(prev, n_out)

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return self.out(self.body(z))


def kl_normal(mu: torch.Tensor, logvar: torch.Tensor) -> torch.Tensor:
    """KL(N(μ, σ²) || N(0, I)), summed over the code, averaged over the batch."""
    return 0.5 * torch.mean(torch.sum(mu.pow(2) + logvar.exp() - 1.0 - logvar, dim=-1))


class FaceModel(nn.Module):
    def __init__(self, cfg: VAEConfig, n_vertices: int):
        super().__init__()
        self.cfg = cfg
        self.n_vertices = n_vertices
        n3 = 3 * n_vertices
        s = cfg.leaky_slope
        self.id_encoder = VAEEncoder(n3, cfg.n_id, cfg.id_blocks, s)
        self.exp_encoder = VAEEncoder(BLENDSHAPE_COUNT, cfg.n_exp, cfg.exp_blocks, s)
        self.decoder = Decoder(cfg.n_id + cfg.n_exp, n3, tuple(cfg.decoder_hidden), cfg.decoder_blocks, s)
        self.register_buffer("reference", torch.zeros(n3))  # mean neutral of the training identities (cm)
        self.register_buffer("id_scale", torch.ones(()))  # std of (neutral − reference), cm
        self.register_buffer("out_scale", torch.ones(()))  # std of the target displacements, cm
        mask = torch.ones(BLENDSHAPE_COUNT)
        mask[NEUTRAL_INDEX] = 0.0  # `_neutral` is a detector score, not a shape: ignored
        self.register_buffer("exp_mask", mask)

    # -- the three parts, in centimetres ---------------------------------------------------------
    def encode_identity(self, neutral_disp: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, 3V) neutral − reference → μ_id, log σ²_id."""
        return self.id_encoder(neutral_disp / self.id_scale)

    def encode_expression(self, weights: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, 52) blendweights → μ_exp, log σ²_exp."""
        return self.exp_encoder(weights * self.exp_mask)

    def decode(self, z_id: torch.Tensor, z_exp: torch.Tensor) -> torch.Tensor:
        """Codes → (B, 3V) displacements from the reference mesh."""
        return self.decoder(torch.cat([z_id, z_exp], dim=-1)) * self.out_scale

    def forward(self, neutral_disp: torch.Tensor, weights: torch.Tensor, sample: bool = False):
        mu_id, lv_id = self.encode_identity(neutral_disp)
        mu_exp, lv_exp = self.encode_expression(weights)
        if sample:  # re-parameterisation: z = μ + σ·ε
            z_id = mu_id + torch.randn_like(mu_id) * torch.exp(0.5 * lv_id)
            z_exp = mu_exp + torch.randn_like(mu_exp) * torch.exp(0.5 * lv_exp)
        else:
            z_id, z_exp = mu_id, mu_exp
        return self.decode(z_id, z_exp), (mu_id, lv_id), (mu_exp, lv_exp)

    @torch.no_grad()
    def predict_meshes(self, neutrals: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
        """(B, V, 3) neutral meshes + (B, 52) blendweights → (B, V, 3) expression meshes (means, no sampling)."""
        b = neutrals.shape[0]
        disp = neutrals.reshape(b, -1) - self.reference
        out, _, _ = self.forward(disp, weights, sample=False)
        return (out + self.reference).reshape(b, -1, 3)


class IdentityPart(nn.Module):
    """Export wrapper: neutral mesh (B, 3V) in cm → identity code μ_id."""

    def __init__(self, model: FaceModel):
        super().__init__()
        self.model = model

    def forward(self, neutral: torch.Tensor) -> torch.Tensor:
        return self.model.encode_identity(neutral - self.model.reference)[0]


class ExpressionPart(nn.Module):
    """Export wrapper: blendweights (B, 52) → expression code μ_exp."""

    def __init__(self, model: FaceModel):
        super().__init__()
        self.model = model

    def forward(self, weights: torch.Tensor) -> torch.Tensor:
        return self.model.encode_expression(weights)[0]


class DecoderPart(nn.Module):
    """Export wrapper: (z_id, z_exp) → vertex positions (B, 3V) in cm (reference + displacements)."""

    def __init__(self, model: FaceModel):
        super().__init__()
        self.model = model

    def forward(self, z_id: torch.Tensor, z_exp: torch.Tensor) -> torch.Tensor:
        return self.model.decode(z_id, z_exp) + self.model.reference
