"""Train the canonical-expression CNN (Fig. 5) or the r-CNN (Fig. 6) on FER2013, CK+ or image folders.

Usage:
    python -m training.cnn.train --config tiny|seed000|seed001|seed002 --data SPEC --out DIR
        [--rcnn] [--init CKPT] [--epochs N] [--seed S] [--limit N] [--set key=value ...]

SPEC: a FER2013 .csv, a CK+ root (cohn-kanade-images/ + Emotion/), a folder per class (or
train/ val/ test/ each with one), or 'synthetic[:N]' (the generated smoke set, N per class).

Optimiser (seed 002 §3.1 unless the config says otherwise): SGD momentum 0.9, weight decay 5e-4,
lr 0.01 divided by 10 every 10 epochs, batch 50; split 8:1:1 (or the data's own split). The
checkpoint with the lowest validation loss is DIR/best.pt; DIR/last.pt is the final state; both
carry their config. DIR/history.json has one row per epoch, DIR/summary.json the test metrics.

--rcnn trains the r-CNN: the handcrafted path (HoG + LBP -> PCA fitted on the training images)
is fused with the conv-4 output; phase 1 trains everything with W_h starting at zero until the
validation loss stops improving (rcnn_patience epochs, at most rcnn_phase1_epochs); then W_h is
frozen and phase 2 trains the rest for rcnn_phase2_epochs. --init CKPT starts the CNN path (and,
for a plain CNN, the whole network) from a trained CNN checkpoint of the same conv config.

Same seed, same data, same machine: the same weights (deterministic algorithms, seeded generators).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from .augment import augment_config
from .checkpoint import load_checkpoint, save_checkpoint
from .config import CNNConfig, preset
from .datasets import FaceDataset, load_dataset, split_indices
from .labels import CANONICAL_LABELS
from .model import build_model, count_parameters


def _to_tensor(images: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(images)).float().div_(255.0).unsqueeze(1)


def _to_uint8(batch: torch.Tensor) -> np.ndarray:
    return (batch.squeeze(1).clamp(0, 1) * 255.0 + 0.5).to(torch.uint8).numpy()


@torch.no_grad()
def evaluate(model, images: np.ndarray, labels: np.ndarray, handcrafted: np.ndarray | None = None,
             batch_size: int = 256) -> dict:
    """Mean cross-entropy, accuracy and the confusion matrix (rows = truth) over a set."""
    model.eval()
    n = len(labels)
    if n == 0:
        return {"loss": float("nan"), "accuracy": float("nan"), "n": 0}
    loss, correct = 0.0, 0
    conf = np.zeros((len(CANONICAL_LABELS),) * 2, dtype=np.int64)
    for i in range(0, n, batch_size):
        x = _to_tensor(images[i:i + batch_size])
        y = torch.from_numpy(labels[i:i + batch_size])
        logits = model(x) if handcrafted is None else model(x, torch.from_numpy(handcrafted[i:i + batch_size]))
        loss += float(F.cross_entropy(logits, y, reduction="sum"))
        pred = logits.argmax(1)
        correct += int((pred == y).sum())
        np.add.at(conf, (y.numpy(), pred.numpy()), 1)
    return {"loss": loss / n, "accuracy": correct / n, "n": n, "confusion": conf.tolist()}


class Trainer:
    """One training run; `run()` does everything and returns the summary dict."""

    def __init__(self, cfg: CNNConfig, data, out, kind: str = "cnn", init=None, limit: int | None = None,
                 log=print):
        self.cfg, self.kind, self.out, self.log = cfg, kind, Path(out), log
        self.init, self.limit = init, limit
        self.data = data
        self.history: list[dict] = []

    # ---- setup --------------------------------------------------------------------------------
    def _setup(self):
        cfg = self.cfg
        torch.manual_seed(cfg.seed)
        ds = self.data if isinstance(self.data, FaceDataset) else load_dataset(
            str(self.data), cfg.input_size, self.limit, cfg.seed, log=self.log)
        if ds.images.shape[1:] != (cfg.input_size, cfg.input_size):
            raise ValueError(f"dataset images are {ds.images.shape[1:]}, config wants {cfg.input_size}")
        self.ds = ds
        self.split = split_indices(ds, cfg.split, cfg.seed)
        self.log(f"data {ds.source}: {len(ds)} images, classes {ds.class_counts()}, "
                 + ", ".join(f"{k} {len(v)}" for k, v in self.split.items()))
        if len(self.split["train"]) == 0:
            raise ValueError("the training split is empty")
        self.hand = {}
        hdim = None
        if self.kind == "rcnn":
            from .handcrafted import fit_pca, handcrafted_features

            t0 = time.monotonic()
            for k, idx in self.split.items():
                self.hand[k] = handcrafted_features(ds.images[idx], cfg)
            hdim = self.hand["train"].shape[1]
            rng = np.random.default_rng(cfg.seed)
            fit_idx = rng.permutation(len(self.split["train"]))[:cfg.pca_fit_max]
            self.pca = fit_pca(self.hand["train"][fit_idx], cfg.pca_dim)
            self.log(f"handcrafted {'+'.join(cfg.handcrafted_blocks)}: {hdim} values -> PCA {cfg.pca_dim} "
                     f"({100 * self.pca[2].sum():.1f} % of the variance, fitted on {len(fit_idx)} images) "
                     f"in {time.monotonic() - t0:.1f} s")
        self.model = build_model(cfg, self.kind, hdim)
        if self.kind == "rcnn":
            self.model.set_pca(self.pca[0], self.pca[1])
        if self.init is not None:
            src, src_cfg, _ = load_checkpoint(self.init)
            if src.kind != "cnn" or src_cfg.conv != cfg.conv or src_cfg.input_size != cfg.input_size:
                raise ValueError(f"--init {self.init}: needs a CNN checkpoint with the same conv stages and input size")
            if self.kind == "cnn":
                self.model.load_state_dict(src.state_dict())
            else:
                self.model.load_trunk(src)
            self.log(f"initialised from {self.init}")
        self.log(f"model {self.kind} ({cfg.preset}): {count_parameters(self.model):,} weights, input "
                 f"{cfg.input_size}x{cfg.input_size}")
        self.gen = torch.Generator().manual_seed(cfg.seed + 1)

    # ---- one phase ------------------------------------------------------------------------------
    def _phase(self, name: str, epochs: int, patience: int | None = None) -> None:
        cfg, model = self.cfg, self.model
        params = [p for p in model.parameters() if p.requires_grad]
        opt = torch.optim.SGD(params, lr=cfg.lr, momentum=cfg.momentum, weight_decay=cfg.weight_decay)
        sched = torch.optim.lr_scheduler.StepLR(opt, step_size=cfg.lr_step_epochs, gamma=cfg.lr_gamma)
        tr = self.split["train"]
        x_all, y_all = self.ds.images[tr], self.ds.labels[tr]
        best_phase, stale = float("inf"), 0
        n_batches = (len(tr) + cfg.batch_size - 1) // cfg.batch_size
        for ep in range(epochs):
            t0 = time.monotonic()
            model.train()
            order = torch.randperm(len(tr), generator=self.gen).numpy()
            total, seen, correct = 0.0, 0, 0
            for b in range(n_batches):
                idx = order[b * cfg.batch_size:(b + 1) * cfg.batch_size]
                if len(idx) < 2 and cfg.batch_norm:
                    continue  # batch norm cannot train on a single image
                x = augment_config(_to_tensor(x_all[idx]), cfg, self.gen)
                y = torch.from_numpy(y_all[idx])
                if self.kind == "rcnn":
                    from .handcrafted import handcrafted_features

                    h = torch.from_numpy(handcrafted_features(_to_uint8(x), cfg))
                    logits = model(x, h)
                else:
                    logits = model(x)
                loss = F.cross_entropy(logits, y)
                opt.zero_grad(set_to_none=True)
                loss.backward()
                opt.step()
                total += loss.item() * len(idx)
                seen += len(idx)
                correct += int((logits.argmax(1) == y).sum())
                if n_batches >= 50 and (b + 1) % max(n_batches // 10, 1) == 0:
                    self.log(f"  {name} epoch {ep + 1} batch {b + 1}/{n_batches} loss {total / seen:.4f}")
            lr = opt.param_groups[0]["lr"]
            sched.step()
            val = self._eval("val")
            row = {"phase": name, "epoch": len(self.history) + 1, "train_loss": total / max(seen, 1),
                   "train_accuracy": correct / max(seen, 1), "val_loss": val["loss"],
                   "val_accuracy": val["accuracy"], "lr": lr,
                   "seconds": round(time.monotonic() - t0, 2)}
            self.history.append(row)
            score = val["loss"] if val["n"] else row["train_loss"]
            improved = score < self.best_score
            if improved:
                self.best_score = score
                self._save("best.pt", row)
            self.log(f"{name} epoch {ep + 1}/{epochs}: train loss {row['train_loss']:.4f} acc "
                     f"{row['train_accuracy']:.3f} | val loss {row['val_loss']:.4f} acc {row['val_accuracy']:.3f}"
                     f" | lr {row['lr']:.2g} | {row['seconds']:.1f} s{' *' if improved else ''}")
            if patience is not None:
                if score < best_phase - 1e-4:
                    best_phase, stale = score, 0
                else:
                    stale += 1
                    if stale >= patience:
                        self.log(f"{name}: converged (no val-loss gain in {patience} epochs)")
                        break

    def _eval(self, part: str) -> dict:
        idx = self.split[part]
        return evaluate(self.model, self.ds.images[idx], self.ds.labels[idx], self.hand.get(part))

    def _save(self, name: str, row: dict | None = None) -> None:
        save_checkpoint(self.out / name, self.model, self.cfg, epoch=row["epoch"] if row else None,
                        metrics=row, data={"source": self.ds.source,
                                           "sizes": {k: int(len(v)) for k, v in self.split.items()}},
                        history=self.history)

    # ---- everything ------------------------------------------------------------------------------
    def run(self) -> dict:
        was = (torch.are_deterministic_algorithms_enabled(), torch.is_deterministic_algorithms_warn_only_enabled())
        torch.use_deterministic_algorithms(True, warn_only=True)
        try:
            return self._run()
        finally:  # a process-wide switch: leave it as the caller had it
            torch.use_deterministic_algorithms(was[0], warn_only=was[1])

    def _run(self) -> dict:
        t_start = time.monotonic()
        self.out.mkdir(parents=True, exist_ok=True)
        self._setup()
        (self.out / "config.json").write_text(json.dumps(self.cfg.to_dict(), indent=2) + "\n")
        self.best_score = float("inf")
        extra = {}
        if self.kind == "cnn":
            self._phase("train", self.cfg.epochs)
        else:
            self._phase("phase1", self.cfg.rcnn_phase1_epochs, patience=self.cfg.rcnn_patience)
            self.model.freeze_handcrafted()
            w = self.model.fc1_handcrafted.weight
            self.w_h_phase1 = w.detach().clone()
            extra["w_h_abs_mean_after_phase1"] = float(w.abs().mean())
            self.log(f"W_h frozen (mean |W_h| {extra['w_h_abs_mean_after_phase1']:.3g}); phase 2")
            self.best_score = float("inf")  # best.pt must be a phase-2 (frozen) state
            self._phase("phase2", self.cfg.rcnn_phase2_epochs)
        self._save("last.pt", self.history[-1])
        final = {"val": self._eval("val"), "test": self._eval("test")}
        best_model, _, best_ckpt = load_checkpoint(self.out / "best.pt")
        self.model = best_model
        best = {"epoch": best_ckpt["epoch"], "val": self._eval("val"), "test": self._eval("test")}
        summary = {"config": self.cfg.preset, "kind": self.kind, "data": self.ds.source,
                   "sizes": {k: int(len(v)) for k, v in self.split.items()}, "best": best, "last": final,
                   "seconds": round(time.monotonic() - t_start, 1), **extra}
        (self.out / "history.json").write_text(json.dumps(self.history, indent=2) + "\n")
        (self.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        self.log(f"best epoch {best['epoch']}: val acc {best['val']['accuracy']:.3f}, test acc "
                 f"{best['test']['accuracy']:.3f} ({best['test']['n']} images); {summary['seconds']} s; "
                 f"checkpoints in {self.out}")
        return summary


def train(cfg: CNNConfig, data, out, kind: str = "cnn", init=None, limit=None, log=print) -> dict:
    """Train and return the summary (see the module docstring); `data` is a SPEC or a FaceDataset."""
    return Trainer(cfg, data, out, kind, init, limit, log).run()


def parse_overrides(items) -> dict:
    """['lr=0.001', 'aug_flip=false', 'fc=[64,32]'] -> values parsed as JSON where they parse."""
    out = {}
    for item in items or ():
        if "=" not in item:
            raise argparse.ArgumentTypeError(f"--set needs key=value, got {item!r}")
        k, v = item.split("=", 1)
        try:
            out[k.strip()] = json.loads(v)
        except json.JSONDecodeError:
            out[k.strip()] = v
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.cnn.train", description=__doc__.split("\n")[0])
    ap.add_argument("--config", default="seed000", help="preset: tiny, seed000 (default), seed001, seed002")
    ap.add_argument("--data", required=True, help="FER2013 .csv, CK+ root, folder per class, or synthetic[:N]")
    ap.add_argument("--out", required=True, type=Path, help="output folder for checkpoints and logs")
    ap.add_argument("--rcnn", action="store_true", help="train the r-CNN (Fig. 6) instead of the CNN (Fig. 5)")
    ap.add_argument("--init", type=Path, help="start from a trained CNN checkpoint")
    ap.add_argument("--epochs", type=int, help="override the preset's epochs (CNN) / phase lengths stay")
    ap.add_argument("--seed", type=int)
    ap.add_argument("--limit", type=int, help="load at most this many images (per class for folders)")
    ap.add_argument("--set", action="append", metavar="KEY=VALUE", help="override any CNNConfig field")
    args = ap.parse_args(argv)
    over = parse_overrides(args.set)
    if args.epochs is not None:
        over["epochs"] = args.epochs
    if args.seed is not None:
        over["seed"] = args.seed
    cfg = CNNConfig.from_dict({**preset(args.config).to_dict(), **over})
    train(cfg, args.data, args.out, "rcnn" if args.rcnn else "cnn", args.init, args.limit)
    return 0


if __name__ == "__main__":
    sys.exit(main())
