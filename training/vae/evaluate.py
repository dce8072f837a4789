"""Evaluate a trained face model on held-out identities, against the linear blendshape baseline.

    python -m training.vae.evaluate data/vae/seed/model.pt [--json OUT.json]
    python -m training.vae.evaluate data/vae/mine/model.pt --data faces.csv

The held-out identities are the ones the checkpoint names: for synthetic data, the generator's
test identities for the checkpoint's config (never seen in training); for a CSV, the identities
listed in the checkpoint. Both models get the same inputs — each test identity's neutral mesh and
the blendweights of each of its expression meshes — and are scored on the same meshes:

    error = mean over expression meshes of the mean per-vertex Euclidean distance, in millimetres

(the neutral rows are left out of that mean: they are the input; ``vae_neutral_mm`` reports how well
the VAE reproduces them through its identity code). The landmark model is scored the same way,
from the 2D landmarks of each test mesh (frontal projection, no noise).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import torch

from .landmarks import landmark_inputs, predict_from_landmarks
from .linear import LinearBlendshapeModel
from .train import load_checkpoint


def per_vertex_mm(pred: np.ndarray, true: np.ndarray) -> np.ndarray:
    """(N, V, 3) cm → (N,) mean per-vertex Euclidean error in mm."""
    return 10.0 * np.linalg.norm(pred - true, axis=-1).mean(axis=-1)


def held_out_data(cfg, ckpt: dict, data_csv: Path | None):
    info = ckpt["data"]
    if info["kind"] == "synthetic":
        from .synthetic import generate, test_expressions

        return generate(cfg.test_identities, test_expressions(cfg), cfg.seed + 100003, "test")
    from .dataset import load_csv, split_identities

    path = Path(data_csv or info["path"])
    return split_identities(load_csv(path), info["test_identities"])[1]


def evaluate(ckpt_path: Path, data_csv: Path | None = None) -> dict:
    cfg, face, lm, ckpt = load_checkpoint(ckpt_path)
    test = held_out_data(cfg, ckpt, data_csv)
    linear = LinearBlendshapeModel(ckpt["linear_deltas"].double().numpy())
    neutrals = test.neutrals[test.identity]
    expr = np.array([n != "neutral" for n in test.expression_names])
    with torch.no_grad():
        vae = face.predict_meshes(torch.as_tensor(neutrals, dtype=torch.float32),
                                  torch.as_tensor(test.weights, dtype=torch.float32)).double().numpy()
    lin = linear.predict(neutrals, test.weights)
    e_vae, e_lin = per_vertex_mm(vae, test.meshes), per_vertex_mm(lin, test.meshes)
    res = {
        "checkpoint": str(ckpt_path),
        "preset": cfg.preset,
        "data": ckpt["data"]["kind"],
        "test_identities": test.n_identities,
        "test_meshes": int(expr.sum()),
        "vae_mm": float(e_vae[expr].mean()),
        "linear_mm": float(e_lin[expr].mean()),
        "vae_neutral_mm": float(e_vae[~expr].mean()) if (~expr).any() else None,
        "vae_median_mm": float(np.median(e_vae[expr])),
        "linear_median_mm": float(np.median(e_lin[expr])),
        "vae_better_fraction": float((e_vae[expr] < e_lin[expr]).mean()),
        "per_identity": [
            {"identity": test.identity_names[i],
             "vae_mm": float(e_vae[expr & (test.identity == i)].mean()),
             "linear_mm": float(e_lin[expr & (test.identity == i)].mean())}
            for i in range(test.n_identities) if (expr & (test.identity == i)).any()
        ],
    }
    if lm is not None and test.meshes.shape[1] >= 468:
        meshes_t = torch.as_tensor(test.meshes, dtype=torch.float32)
        pred = predict_from_landmarks(face, lm, torch.as_tensor(neutrals, dtype=torch.float32),
                                      landmark_inputs(meshes_t)).double().numpy()
        res["landmark_mm"] = float(per_vertex_mm(pred, test.meshes)[expr].mean())
    res["vae_beats_linear"] = res["vae_mm"] < res["linear_mm"]
    return res


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.vae.evaluate", description=__doc__.split("\n\n")[0])
    ap.add_argument("checkpoint", type=Path)
    ap.add_argument("--data", type=Path, help="the CSV dataset, when the checkpoint's path moved")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args(argv)
    res = evaluate(args.checkpoint, args.data)
    print(f"held-out identities: {res['test_identities']}  expression meshes: {res['test_meshes']}")
    print("mean per-vertex error (mm)        mean    median")
    print(f"  VAE (neutral + blendweights)  {res['vae_mm']:7.3f}  {res['vae_median_mm']:7.3f}")
    print(f"  linear blendshape model       {res['linear_mm']:7.3f}  {res['linear_median_mm']:7.3f}")
    if "landmark_mm" in res:
        print(f"  VAE from 2D landmarks         {res['landmark_mm']:7.3f}")
    if res["vae_neutral_mm"] is not None:
        print(f"  VAE neutral reconstruction    {res['vae_neutral_mm']:7.3f}")
    print(f"VAE better on {100 * res['vae_better_fraction']:.0f} % of the meshes; "
          f"VAE {'beats' if res['vae_beats_linear'] else 'does NOT beat'} the linear model")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
