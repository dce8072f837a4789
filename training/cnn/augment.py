"""Training augmentation, seed 000 [0062]: random crop, horizontal flip, aspect-ratio perturbation.

All three are one affine resampling per image (``affine_grid`` + bilinear ``grid_sample``, border
replicate), so a batch is augmented in one call and the output keeps the input's size:

    crop    keep a square of side c in [aug_crop_min, 1] of the image at a random position
    aspect  stretch the crop by r in [1/(1+aug_aspect), 1+aug_aspect] (log-uniform): width c*sqrt(r),
            height c/sqrt(r), so the face's aspect ratio changes by r once resized back
    flip    mirror horizontally with probability 1/2 (aug_flip)

Randomness comes only from the torch.Generator passed in: the same generator state gives the same
batch.
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F


def random_affine(n: int, crop_min: float, aspect: float, flip: bool, generator: torch.Generator) -> torch.Tensor:
    """(n, 2, 3) affine_grid matrices (output -> input, normalised coordinates)."""
    u = torch.rand(n, 5, generator=generator, dtype=torch.float64)
    c = crop_min + (1.0 - crop_min) * u[:, 0]
    log_r = math.log1p(aspect) * (2.0 * u[:, 1] - 1.0)
    sx = c * torch.exp(0.5 * log_r)
    sy = c * torch.exp(-0.5 * log_r)
    # Keep the sampled window inside the image where it fits; centre it where it cannot.
    tx = (1.0 - sx).clamp(min=0.0) * (2.0 * u[:, 2] - 1.0)
    ty = (1.0 - sy).clamp(min=0.0) * (2.0 * u[:, 3] - 1.0)
    if flip:
        sx = torch.where(u[:, 4] < 0.5, -sx, sx)
    theta = torch.zeros(n, 2, 3, dtype=torch.float64)
    theta[:, 0, 0], theta[:, 0, 2] = sx, tx
    theta[:, 1, 1], theta[:, 1, 2] = sy, ty
    return theta.float()


def augment(images: torch.Tensor, crop_min: float = 0.85, aspect: float = 0.1, flip: bool = True,
            generator: torch.Generator | None = None) -> torch.Tensor:
    """Augment a float batch (N, C, H, W); returns a new tensor of the same shape and dtype."""
    if images.ndim != 4:
        raise ValueError(f"expected a (N, C, H, W) batch, got shape {tuple(images.shape)}")
    if generator is None:
        generator = torch.Generator().manual_seed(0)
    theta = random_affine(images.shape[0], crop_min, aspect, flip, generator).to(images.device)
    grid = F.affine_grid(theta, list(images.shape), align_corners=False)
    return F.grid_sample(images, grid, mode="bilinear", padding_mode="border", align_corners=False)


def augment_config(images: torch.Tensor, cfg, generator: torch.Generator) -> torch.Tensor:
    """augment() with a CNNConfig's aug_* fields."""
    return augment(images, cfg.aug_crop_min, cfg.aug_aspect, cfg.aug_flip, generator)
