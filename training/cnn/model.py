"""The canonical-expression CNN (seed 000 Fig. 5) and the r-CNN fusion (Fig. 6, [0056]-[0064]).

CanonicalCNN: grey image (N, 1, S, S) in [0, 1] -> conv stages (conv + ReLU [+ max-pool]) ->
flatten -> hidden FC layers (ReLU, dropout) -> 7 logits in labels.CANONICAL_LABELS order. The input
is standardised inside the network (config.input_mean / input_std).

RCNN: two paths over the same normalised crop ([0058]):
  * CNN path: the same conv stages; their output (conv 4, 612) is flattened;
  * handcrafted path: recognition.features blocks (HoG + LBP of the crop, computed outside the
    network) -> PCA ([0060]), stored in the network as fixed buffers (mean, whitened components).
  * fusion ([0061]): FC (1) 616 = ReLU(W_c conv4 + W_h pca + b), FC (2) 618 -> 7 logits.
    FC (1)'s weights are two separate blocks W_c (fc1_conv) and W_h (fc1_handcrafted), as in [0063].
    [0064]: one block starts at zero; after convergence W_h is fixed (``freeze_handcrafted``).
    Which block starts at zero is config.rcnn_zero_init: "handcrafted" (default, W_h = 0, so the
    fused network starts out as the CNN alone and the handcrafted path only adds what it can) or
    "conv" (the seed's literal text, "W_c^7 initialized to zero").
"""

from __future__ import annotations

import torch
import torch.nn as nn

from .config import CNNConfig
from .labels import NUM_CLASSES


class ConvTrunk(nn.Module):
    """The conv stages of a config; forward gives the last stage's output (N, C, H, W)."""

    def __init__(self, cfg: CNNConfig):
        super().__init__()
        layers: list[nn.Module] = []
        cin = 1
        for st in cfg.conv:
            layers.append(nn.Conv2d(cin, st.channels, st.kernel, st.stride, st.padding, bias=not cfg.batch_norm))
            if cfg.batch_norm:
                layers.append(nn.BatchNorm2d(st.channels))
            layers.append(nn.ReLU(inplace=True))
            if st.pool_kernel:
                layers.append(nn.MaxPool2d(st.pool_kernel, st.pool_stride or st.pool_kernel, st.pool_padding))
            cin = st.channels
        self.layers = nn.Sequential(*layers)
        self.register_buffer("mean", torch.tensor(float(cfg.input_mean)), persistent=False)
        self.register_buffer("std", torch.tensor(float(cfg.input_std)), persistent=False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.layers((x - self.mean) / self.std)


def trunk_output_shape(cfg: CNNConfig) -> tuple[int, int, int]:
    """(C, H, W) of the conv stages' output for the config's input size."""
    with torch.no_grad():
        out = ConvTrunk(cfg).eval()(torch.zeros(1, 1, cfg.input_size, cfg.input_size))
    return tuple(out.shape[1:])


def _mlp(n_in: int, widths, dropout: float) -> tuple[nn.Sequential, int]:
    layers: list[nn.Module] = []
    for w in widths:
        if dropout > 0:
            layers.append(nn.Dropout(dropout))
        layers += [nn.Linear(n_in, w), nn.ReLU(inplace=True)]
        n_in = w
    return nn.Sequential(*layers), n_in


class CanonicalCNN(nn.Module):
    """Fig. 5: conv stages -> FC ... -> 7 logits."""

    kind = "cnn"

    def __init__(self, cfg: CNNConfig):
        super().__init__()
        self.cfg = cfg
        self.trunk = ConvTrunk(cfg)
        c, h, w = trunk_output_shape(cfg)
        self.hidden, n = _mlp(c * h * w, cfg.fc, cfg.dropout)
        self.out = nn.Linear(n, NUM_CLASSES)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        """The last hidden FC layer's output (seed 001/002's expression feature, 512-d for those presets)."""
        return self.hidden(torch.flatten(self.trunk(x), 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.out(self.features(x))


class RCNN(nn.Module):
    """Fig. 6: CNN path + handcrafted path (PCA) fused by FC (1) and FC (2)."""

    kind = "rcnn"

    def __init__(self, cfg: CNNConfig, handcrafted_dim: int):
        super().__init__()
        self.cfg = cfg
        self.trunk = ConvTrunk(cfg)
        c, h, w = trunk_output_shape(cfg)
        self.conv_dim, self.handcrafted_dim = c * h * w, int(handcrafted_dim)
        # PCA ([0060]): z = (f - mean) @ components, components already divided by the component std.
        self.register_buffer("pca_mean", torch.zeros(self.handcrafted_dim))
        self.register_buffer("pca_components", torch.zeros(self.handcrafted_dim, cfg.pca_dim))
        self.register_buffer("handcrafted_frozen", torch.tensor(False))
        self.drop = nn.Dropout(cfg.dropout) if cfg.dropout > 0 else nn.Identity()
        self.fc1_conv = nn.Linear(self.conv_dim, cfg.fusion_hidden)  # W_c^7 (+ the bias)
        self.fc1_handcrafted = nn.Linear(cfg.pca_dim, cfg.fusion_hidden, bias=False)  # W_h^7
        self.fc2 = nn.Linear(cfg.fusion_hidden, NUM_CLASSES)  # FC (2) 618
        zero = self.fc1_handcrafted if cfg.rcnn_zero_init == "handcrafted" else self.fc1_conv
        nn.init.zeros_(zero.weight)

    def set_pca(self, mean, components) -> None:
        self.pca_mean.copy_(torch.as_tensor(mean, dtype=torch.float32))
        self.pca_components.copy_(torch.as_tensor(components, dtype=torch.float32))

    def load_trunk(self, cnn: CanonicalCNN) -> None:
        """Start the CNN path from a trained CanonicalCNN of the same conv config."""
        self.trunk.load_state_dict(cnn.trunk.state_dict())

    def freeze_handcrafted(self) -> None:
        """[0064]: upon convergence the handcrafted-path weights W_h are fixed."""
        self.fc1_handcrafted.weight.requires_grad_(False)
        self.handcrafted_frozen.fill_(True)

    def _apply_frozen_flag(self) -> None:
        if bool(self.handcrafted_frozen):
            self.fc1_handcrafted.weight.requires_grad_(False)

    def forward(self, x: torch.Tensor, handcrafted: torch.Tensor) -> torch.Tensor:
        conv = torch.flatten(self.trunk(x), 1)
        z = (handcrafted - self.pca_mean) @ self.pca_components
        h = torch.relu(self.fc1_conv(self.drop(conv)) + self.fc1_handcrafted(z))
        return self.fc2(h)


def build_model(cfg: CNNConfig, kind: str = "cnn", handcrafted_dim: int | None = None) -> nn.Module:
    if kind == "cnn":
        return CanonicalCNN(cfg)
    if kind == "rcnn":
        if handcrafted_dim is None:
            from .handcrafted import handcrafted_dim as hd

            handcrafted_dim = hd(cfg)
        return RCNN(cfg, handcrafted_dim)
    raise ValueError(f"unknown model kind {kind!r} (cnn | rcnn)")


def count_parameters(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())
