"""Self-describing checkpoints: weights + the CNNConfig + labels + what the model was trained on."""

from __future__ import annotations

from pathlib import Path

import torch

from .config import CNNConfig
from .labels import CANONICAL_LABELS

FORMAT = "mimic.cnn-checkpoint"
VERSION = 1


def save_checkpoint(path, model, cfg: CNNConfig, **extra) -> None:
    """Write weights, config (as a dict), labels, model kind and `extra` (epoch, metrics, data ...)."""
    ckpt = {
        "format": FORMAT,
        "version": VERSION,
        "kind": model.kind,
        "config": cfg.to_dict(),
        "labels": list(CANONICAL_LABELS),
        "handcrafted_dim": getattr(model, "handcrafted_dim", None),
        "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()},
        "torch_version": torch.__version__,
        **extra,
    }
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".part")
    torch.save(ckpt, tmp)
    tmp.replace(path)


def load_checkpoint(path, map_location="cpu"):
    """(model in eval mode, CNNConfig, the checkpoint dict); ValueError for a foreign file."""
    from .model import build_model

    ckpt = torch.load(Path(path), map_location=map_location, weights_only=False)
    if not isinstance(ckpt, dict) or ckpt.get("format") != FORMAT:
        raise ValueError(f"{path}: not a {FORMAT} file")
    if ckpt.get("version") != VERSION:
        raise ValueError(f"{path}: checkpoint version {ckpt.get('version')}, this code reads {VERSION}")
    if list(ckpt["labels"]) != list(CANONICAL_LABELS):
        raise ValueError(f"{path}: label order {ckpt['labels']} differs from {list(CANONICAL_LABELS)}")
    cfg = CNNConfig.from_dict(ckpt["config"])
    model = build_model(cfg, ckpt["kind"], ckpt.get("handcrafted_dim"))
    model.load_state_dict(ckpt["state_dict"])
    if ckpt["kind"] == "rcnn":
        model._apply_frozen_flag()
    return model.eval(), cfg, ckpt
