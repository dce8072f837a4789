"""The browser's default semantic face model: train, evaluate, export and document it in one command.

    python -m training.vae.ship --out models/face                       # ≈4.5 CPU-minutes, 1 thread
    python -m training.vae.ship --out models/face --checkpoint data/vae/shipped/model.pt   # reuse a run

Writes into ``--out`` (what ``npm run setup`` verifies and copies to public/models/face/):

    identity_encoder.onnx, expression_encoder.onnx, decoder.onnx, landmark_model.onnx
    linear.bin        the linear blendshape baseline fitted to the same training rows (layout in vae.json)
    vae.json          sizes, reference mesh, triangles, names, per-file sha256 (training.vae.export),
                      plus ``linear``, ``evaluation`` and ``provenance``
    MODEL_CARD_semantic_face.md
    SHA256SUMS        sha256 of every file above (``sha256sum -c`` format); setup checks it

The training run (checkpoint, logs, eval.json) stays in ``--work`` (default data/vae/shipped).
The model is the ``browser`` preset with the identity code widened to 32 (see ``SHIPPED``).
Training is deterministic for the seed with one torch thread on one machine; another CPU may round
differently, so a rerun reproduces the numbers closely, not necessarily the bytes.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

from .config import VAEConfig, preset

# The browser preset's n_id = 16 cannot beat the linear model: a 16-dimensional linear subspace of
# the synthetic identities already leaves 0.37 mm of neutral error (22 dims: 0.07, 32: 0.035) —
# more than the linear model's whole expression error (0.43 mm), which is handed the exact neutral.
# Measured with n_id 16, 4000 identities, 150 epochs: VAE 0.691 mm vs linear 0.432 mm. With 32 the
# identity encoder grows by 23 k weights (0.46 M → 0.49 M).
SHIPPED_OVERRIDES = {"n_id": 32, "train_identities": 6000, "epochs": 200}
SHIPPED: VAEConfig = preset("browser", **SHIPPED_OVERRIDES)
COMMAND = "python -m training.vae.ship --out models/face"
LINEAR_FILE = "linear.bin"
CARD_FILE = "MODEL_CARD_semantic_face.md"
SUMS_FILE = "SHA256SUMS"


def train_args(work: Path) -> list[str]:
    """The ``training.vae.train`` arguments of the shipped run."""
    args = ["--preset", "browser", "--out", str(work), "--evaluate"]
    for k, v in SHIPPED_OVERRIDES.items():
        args += ["--set", f"{k}={v}"]
    return args


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_linear(ckpt: dict, out: Path) -> dict:
    """linear.bin: the baseline's deltas, float32 little-endian, blendshape-major; its vae.json entry."""
    deltas = ckpt["linear_deltas"].numpy().astype("<f4")  # (52, V, 3)
    path = out / LINEAR_FILE
    path.write_bytes(deltas.tobytes(order="C"))
    k, v, _ = deltas.shape
    return {
        "file": LINEAR_FILE,
        "sha256": sha256(path),
        "bytes": path.stat().st_size,
        "dtype": "float32",
        "byte_order": "little",
        "shape": [k, 3 * v],
        "layout": "row k = blendshape_names[k] (row 0, _neutral, is all zero), then vertex-major x, y, z in cm",
        "neutral": "reference",
        "formula": "mesh = neutral + sum_k b_k * row_k; neutral = vae.json reference (the mean training neutral) "
                   "or a performer's own neutral",
        "fitted_to": "the face model's training rows (training.vae.linear, ridge 1e-6)",
    }


def card_text(cfg: VAEConfig, meta: dict, ev: dict, ckpt: dict, params: int) -> str:
    """The model card, filled in from the run."""
    data, hist = ckpt["data"], ckpt["history"]
    face_s = hist["face"][-1]["seconds"] if hist["face"] else 0
    lm_s = hist["landmarks"][-1]["seconds"] if hist["landmarks"] else 0
    sizes = ", ".join(f"{f['file']} {f['bytes'] / 1024:.0f} KiB" for f in meta["models"].values())
    worst = max(f["max_abs_diff_vs_torch"] for f in meta["models"].values())
    return f"""# Model card: Mimic semantic face model (browser default)

| | |
|---|---|
| Model | Mimic semantic deep face model (seed 003), preset `{cfg.preset}` with {', '.join(f'{k} = {v}' for k, v in SHIPPED_OVERRIDES.items())} |
| Files | {sizes}, {LINEAR_FILE} {meta['linear']['bytes'] / 1024:.0f} KiB, vae.json; sha256 of each in {SUMS_FILE} |
| Parameters | {params:,} (face model + landmark model) |
| Architecture | identity VAE encoder FC 1404→{cfg.n_id}, {cfg.id_blocks} residual blocks; expression VAE encoder FC 52→{cfg.n_exp}, {cfg.exp_blocks} residual blocks, leaky ReLU {cfg.leaky_slope}; decoder FC {'→'.join(str(h) for h in cfg.decoder_hidden)}→1404; landmark model FC 936→{cfg.landmark_hidden}, {cfg.landmark_blocks} residual blocks → {cfg.n_exp} |
| Trained on | **synthetic data only**: `training.vae.synthetic`, seed {data['seed']}: {data['train_identities']} identities × (1 neutral + {data['expressions_per_identity']} expressions) on MediaPipe's canonical mesh. No real faces, no scans, no people's data. Held out: {data['test_identities']} other synthetic identities × 12 expressions. |
| Training | L1 geometry + KL (kl_id {cfg.kl_id:g}, kl_exp {cfg.kl_exp:g}), Adam lr {cfg.lr:g} fixed, batch {cfg.batch_size}, {cfg.epochs} epochs ({face_s:.0f} s); landmark model {cfg.landmark_epochs} epochs ({lm_s:.0f} s) with identity encoder + decoder frozen. Total {hist['seconds']:.0f} s on {platform.machine()} CPU, 2 cores shared, torch {ckpt['torch']}, 1 thread. |
| Reproduce | `{COMMAND}` (≡ `python -m training.vae.train {' '.join(train_args(Path('data/vae/shipped')))}`, then `python -m training.vae.export`) |
| Evaluation | held-out identities, mean per-vertex error (mm): **VAE {ev['vae_mm']:.3f}** (median {ev['vae_median_mm']:.3f}), **linear blendshape model {ev['linear_mm']:.3f}** (median {ev['linear_median_mm']:.3f}, fitted to the same training rows), VAE from 2D landmarks {ev.get('landmark_mm', float('nan')):.3f}, VAE neutral reconstruction {ev['vae_neutral_mm']:.3f}; VAE better on {100 * ev['vae_better_fraction']:.0f} % of the {ev['test_meshes']} meshes. |
| Export check | max \\|onnxruntime − PyTorch\\| = {worst:.1e} cm on random inputs (opset 17, float32) |
| Inputs | blendweights in MediaPipe's 52-name order (`_neutral` ignored), 0..1 (trained on [0, 1]; beyond it extrapolates); landmarks: 468 (x, y) normalised as in `training.vae.landmarks.normalize_landmarks(points, y_down=True)` after scaling x by the image width and y by its height (vectors: tests/vectors/face_landmark_input.v1.json); a neutral for the identity encoder: 1404 canonical-space cm (`training.vae.capture`). |
| Units | centimetres, MediaPipe's canonical frame (x performer's left, y up, z out of the face) |
| Limitations | the expression rig and identity space are synthetic: the model reproduces that rig, not measured human faces. The landmark model saw orthographic projections of synthetic meshes with ±{cfg.landmark_max_rotation_deg:g}° head rotation; real MediaPipe landmarks (perspective, detector noise, real identities) are outside its training data until it is trained on recorded face data (`python -m training.vae.dataset from-server`). |
| Licence | the project's own: weights trained by Mimic from its own generator; no third-party weights or data. |
"""


def ship(out: Path, work: Path, checkpoint: Path | None = None) -> dict:
    """Train (unless ``checkpoint``), evaluate, export, write linear.bin, the card and SHA256SUMS."""
    from .evaluate import evaluate
    from .export import export
    from .train import load_checkpoint
    from .train import main as train_main

    t0 = time.time()
    if checkpoint is None:
        if train_main(train_args(work)) != 0:
            raise SystemExit("training failed")
        checkpoint = work / "model.pt"
    ev = evaluate(checkpoint)
    if not ev["vae_beats_linear"]:
        raise SystemExit(f"not shipping: VAE {ev['vae_mm']:.3f} mm does not beat linear {ev['linear_mm']:.3f} mm")
    out.mkdir(parents=True, exist_ok=True)
    import torch

    torch.manual_seed(0)  # export's landmark test inputs use torch's global generator: same vae.json every run
    meta = export(checkpoint, out)
    cfg, face, lm, ckpt = load_checkpoint(checkpoint)
    meta["linear"] = write_linear(ckpt, out)
    meta["evaluation"] = {k: ev[k] for k in ("test_identities", "test_meshes", "vae_mm", "linear_mm", "landmark_mm",
                                             "vae_neutral_mm", "vae_median_mm", "linear_median_mm",
                                             "vae_better_fraction", "vae_beats_linear") if k in ev}
    meta["provenance"] = {"command": COMMAND, "torch": ckpt["torch"], "numpy": np.__version__,
                          "licence": "project-trained weights (Mimic); no third-party weights or data",
                          "model_card": CARD_FILE}
    (out / "vae.json").write_text(json.dumps(meta))
    params = sum(p.numel() for p in face.parameters()) + (sum(p.numel() for p in lm.parameters()) if lm else 0)
    (out / CARD_FILE).write_text(card_text(cfg, meta, ev, ckpt, params))
    files = sorted(p.name for p in out.iterdir() if p.is_file() and p.name != SUMS_FILE)
    (out / SUMS_FILE).write_text("".join(f"{sha256(out / n)}  {n}\n" for n in files))
    return {"evaluation": ev, "files": files, "seconds": round(time.time() - t0, 1)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.vae.ship", description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("models/face"), help="folder to write (default models/face)")
    ap.add_argument("--work", type=Path, default=Path("data/vae/shipped"), help="training run folder")
    ap.add_argument("--checkpoint", type=Path, help="ship this trained checkpoint instead of training")
    args = ap.parse_args(argv)
    res = ship(args.out, args.work, args.checkpoint)
    ev = res["evaluation"]
    print(f"VAE {ev['vae_mm']:.3f} mm vs linear {ev['linear_mm']:.3f} mm on {ev['test_identities']} held-out identities")
    for name in res["files"]:
        print(f"{args.out / name}  {sha256(args.out / name)}")
    print(f"({res['seconds']:.0f} s) regenerate the vectors next: python -m training.vae.vectors")
    return 0


if __name__ == "__main__":
    sys.exit(main())
