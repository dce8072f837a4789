"""Train the semantic deep face model (and its landmark model) on CPU.

    python -m training.vae.train --preset seed --out data/vae/seed            # synthetic data
    python -m training.vae.train --preset tiny --out /tmp/vae-tiny            # seconds
    python -m training.vae.train --data faces.csv --test-identities 10 --out data/vae/mine
    python -m training.vae.train --preset browser --set epochs=80 --set kl_exp=1e-6 ...

Steps: build the training identities (synthetic generator, or a CSV dataset minus held-out
identities), take the reference mesh as their mean neutral, fit the linear blendshape baseline to
the same rows, train the face model (L1 on geometry + KL on both codes, Adam, fixed learning rate,
re-parameterised sampling), then the landmark model with the identity encoder and decoder frozen.
The checkpoint (``OUT/model.pt``) carries the config, the reference mesh and triangles, the
linear baseline, the data description and the loss history; ``OUT/train_log.json`` repeats the
history. Everything is deterministic for a config's seed (with the default single torch thread;
other thread counts may change float rounding).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
import torch

from .config import PRESETS, VAEConfig, preset
from .landmarks import LandmarkModel, train_landmark_model
from .linear import LinearBlendshapeModel
from .model import FaceModel, kl_normal
from .synthetic import FaceData

CHECKPOINT_FORMAT = "mimic.vae-checkpoint"
CHECKPOINT_VERSION = 1


def seed_everything(seed: int) -> None:
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)


def tensors(data: FaceData) -> dict[str, torch.Tensor]:
    return {
        "neutrals": torch.as_tensor(data.neutrals, dtype=torch.float32),
        "identity": torch.as_tensor(data.identity, dtype=torch.long),
        "weights": torch.as_tensor(data.weights, dtype=torch.float32),
        "meshes": torch.as_tensor(data.meshes, dtype=torch.float32),
    }


def train_face_model(cfg: VAEConfig, data: FaceData, log=print) -> tuple[FaceModel, list[dict]]:
    """Train encoders + decoder end to end; returns the model (eval mode) and per-epoch losses."""
    seed_everything(cfg.seed)
    t = tensors(data)
    n_rows, n_v = t["meshes"].shape[:2]
    model = FaceModel(cfg, n_v)
    reference = t["neutrals"].mean(0).reshape(-1)
    id_disp = t["neutrals"].reshape(t["neutrals"].shape[0], -1) - reference
    target = t["meshes"].reshape(n_rows, -1) - reference
    with torch.no_grad():
        model.reference.copy_(reference)
        model.id_scale.fill_(float(id_disp.std().clamp_min(1e-6)))
        model.out_scale.fill_(float(target.std().clamp_min(1e-6)))
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed)
    history = []
    t0 = time.time()
    log(f"face model: {sum(p.numel() for p in model.parameters()):,} parameters, {n_rows} meshes of "
        f"{t['neutrals'].shape[0]} identities, {cfg.epochs} epochs")
    for epoch in range(1, cfg.epochs + 1):
        model.train()
        perm = torch.randperm(n_rows, generator=gen)
        tot = {"l1": 0.0, "kl_id": 0.0, "kl_exp": 0.0}
        for s in range(0, n_rows, cfg.batch_size):
            idx = perm[s : s + cfg.batch_size]
            out, (mu_i, lv_i), (mu_e, lv_e) = model(id_disp[t["identity"][idx]], t["weights"][idx], sample=True)
            l1 = (out - target[idx]).abs().mean()
            k_id, k_exp = kl_normal(mu_i, lv_i), kl_normal(mu_e, lv_e)
            loss = l1 + cfg.kl_id * k_id + cfg.kl_exp * k_exp
            opt.zero_grad()
            loss.backward()
            opt.step()
            for k, v in (("l1", l1), ("kl_id", k_id), ("kl_exp", k_exp)):
                tot[k] += v.item() * len(idx)
        rec = {"epoch": epoch, "l1_mm": 10 * tot["l1"] / n_rows, "kl_id": tot["kl_id"] / n_rows,
               "kl_exp": tot["kl_exp"] / n_rows, "seconds": round(time.time() - t0, 1)}
        history.append(rec)
        if epoch == 1 or epoch % max(1, cfg.epochs // 20) == 0 or epoch == cfg.epochs:
            log(f"  epoch {epoch:4d}/{cfg.epochs}  L1 {rec['l1_mm']:.3f} mm/coord  KL id {rec['kl_id']:.1f}  "
                f"KL exp {rec['kl_exp']:.1f}  ({rec['seconds']:.0f} s)")
    model.eval()
    return model, history


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def save_checkpoint(path: Path, cfg: VAEConfig, face: FaceModel, lm: LandmarkModel | None,
                    linear: LinearBlendshapeModel, data_info: dict, history: dict, triangles=None) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ckpt = {
        "format": CHECKPOINT_FORMAT,
        "version": CHECKPOINT_VERSION,
        "config": cfg.to_dict(),
        "n_vertices": face.n_vertices,
        "face_state": face.state_dict(),
        "landmark_state": lm.state_dict() if lm is not None else None,
        "linear_deltas": torch.as_tensor(linear.deltas, dtype=torch.float32),
        "reference": face.reference.reshape(-1, 3).clone(),
        "triangles": None if triangles is None else torch.tensor(np.array(triangles), dtype=torch.int32),
        "data": data_info,
        "history": history,
        "torch": torch.__version__,
    }
    tmp = path.with_suffix(".tmp")
    torch.save(ckpt, tmp)
    tmp.replace(path)


def load_checkpoint(path: Path) -> tuple[VAEConfig, FaceModel, LandmarkModel | None, dict]:
    ckpt = torch.load(Path(path), map_location="cpu", weights_only=False)
    if ckpt.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{path} is not a {CHECKPOINT_FORMAT} file")
    cfg = VAEConfig.from_dict(ckpt["config"])
    face = FaceModel(cfg, ckpt["n_vertices"])
    face.load_state_dict(ckpt["face_state"])
    face.eval()
    lm = None
    if ckpt.get("landmark_state") is not None:
        lm = LandmarkModel(cfg)
        lm.load_state_dict(ckpt["landmark_state"])
        lm.eval()
    return cfg, face, lm, ckpt


def load_data(cfg: VAEConfig, data_csv: Path | None, test_identities) -> tuple[FaceData, FaceData, dict, object]:
    """(train, held-out test, description for the checkpoint, triangles or None)."""
    if data_csv is None:
        from .synthetic import train_test
        from .topology import load_topology

        train, test = train_test(cfg)
        info = {"kind": "synthetic", "generator": "training.vae.synthetic", "seed": cfg.seed,
                "train_identities": cfg.train_identities, "test_identities": cfg.test_identities,
                "expressions_per_identity": cfg.expressions_per_identity}
        return train, test, info, load_topology().triangles
    from .dataset import load_csv, read_obj, split_identities

    data = load_csv(data_csv)
    train, test = split_identities(data, test_identities)
    info = {"kind": "csv", "path": str(data_csv), "sha256": file_sha256(data_csv),
            "test_identities": test.identity_names, "train_identities": train.identity_names}
    first_obj = None
    try:
        import csv as _csv

        with open(data_csv, newline="") as fh:
            row = next(_csv.DictReader(fh))
            first_obj = Path(data_csv).parent / row["obj"]
    except Exception:  # noqa: BLE001 - triangles are optional
        pass
    tris = read_obj(first_obj)[1] if first_obj else None
    return train, test, info, tris


def _parse_set(pairs: list[str]) -> dict:
    types = {f.name: f.type for f in fields(VAEConfig)}
    out = {}
    for pair in pairs:
        if "=" not in pair:
            raise SystemExit(f"--set expects key=value, got {pair!r}")
        k, v = pair.split("=", 1)
        if k not in types:
            raise SystemExit(f"--set: unknown config field {k!r}")
        if k == "decoder_hidden":
            out[k] = tuple(int(x) for x in v.split(","))
        elif k == "notes":
            out[k] = json.loads(v)
        else:
            default = getattr(PRESETS["seed"], k)
            out[k] = type(default)(v)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.vae.train", description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="seed", choices=sorted(PRESETS))
    ap.add_argument("--out", type=Path, required=True, help="output folder (model.pt, train_log.json)")
    ap.add_argument("--data", type=Path, help="CSV dataset (see training.vae.dataset); default: synthetic")
    ap.add_argument("--test-identities", default="5",
                    help="with --data: how many identities to hold out (the last N), or comma-separated names")
    ap.add_argument("--epochs", type=int)
    ap.add_argument("--landmark-epochs", type=int)
    ap.add_argument("--seed", type=int)
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override any config field")
    ap.add_argument("--no-landmarks", action="store_true", help="skip the landmark model")
    ap.add_argument("--evaluate", action="store_true", help="evaluate on the held-out identities afterwards")
    ap.add_argument("--threads", type=int, default=1,
                    help="torch CPU threads (default 1: reproducible across machines, and fastest on a busy one)")
    args = ap.parse_args(argv)
    threads_before = torch.get_num_threads()
    torch.set_num_threads(args.threads)
    try:
        return _run(args)
    finally:
        torch.set_num_threads(threads_before)  # callers in the same process (tests) keep theirs


def _run(args) -> int:
    over = _parse_set(args.set)
    for k in ("epochs", "landmark_epochs", "seed"):
        if getattr(args, k) is not None:
            over[k] = getattr(args, k)
    cfg = preset(args.preset, **over)
    t0 = time.time()
    test_spec = int(args.test_identities) if args.test_identities.isdigit() else args.test_identities.split(",")
    print(f"[1/4] data ({'synthetic' if args.data is None else args.data})", flush=True)
    train, test, info, tris = load_data(cfg, args.data, test_spec)
    print(f"      {train.n_identities} training identities ({len(train.identity)} meshes), "
          f"{test.n_identities} held out ({len(test.identity)} meshes)  [{time.time() - t0:.0f} s]", flush=True)
    print("[2/4] linear blendshape baseline (same training rows)", flush=True)
    linear = LinearBlendshapeModel.fit_data(train)
    print("[3/4] face model", flush=True)
    face, hist = train_face_model(cfg, train, log=lambda s: print(s, flush=True))
    lm, lm_hist = None, []
    if not args.no_landmarks and train.meshes.shape[1] >= 468:
        print("[4/4] landmark model (identity encoder + decoder frozen)", flush=True)
        t = tensors(train)
        lm, lm_hist = train_landmark_model(face, cfg, t["neutrals"], t["identity"], t["weights"], t["meshes"],
                                           log=lambda s: print(s, flush=True))
    else:
        print("[4/4] landmark model skipped", flush=True)
    history = {"face": hist, "landmarks": lm_hist, "seconds": round(time.time() - t0, 1)}
    ckpt_path = args.out / "model.pt"
    save_checkpoint(ckpt_path, cfg, face, lm, linear, info, history, tris)
    (args.out / "train_log.json").write_text(json.dumps({"config": cfg.to_dict(), "data": info,
                                                         "history": history}, indent=1))
    print(f"saved {ckpt_path}  (total {time.time() - t0:.0f} s)", flush=True)
    if args.evaluate:
        from .evaluate import main as eval_main

        eval_args = [str(ckpt_path)]
        if args.data is not None:
            eval_args += ["--data", str(args.data)]
        return eval_main(eval_args + ["--json", str(args.out / "eval.json")])
    return 0


if __name__ == "__main__":
    sys.exit(main())
