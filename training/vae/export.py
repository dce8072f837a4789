"""Export a trained face model to ONNX and check onnxruntime against PyTorch.

    python -m training.vae.export data/vae/seed/model.pt --out data/vae/seed/onnx

Writes, with dynamic batch size and float32 throughout:

    identity_encoder.onnx   neutral  (B, 1404) cm            → z_id   (B, n_id)
    expression_encoder.onnx weights  (B, 52)                  → z_exp  (B, n_exp)
    decoder.onnx            z_id (B, n_id), z_exp (B, n_exp)  → vertices (B, 1404) cm (reference + displacements)
    landmark_model.onnx     landmarks (B, 936) normalised     → z_exp  (B, n_exp)   (when trained)
    vae.json                sizes, names, reference mesh, triangles, blendshape names, normalisation
                            landmarks, sha256 of each .onnx and the max |onnxruntime − PyTorch| measured

Encoders export their means (inference uses μ, no sampling).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import torch

from common.blendshapes import BLENDSHAPE_NAMES

from .model import DecoderPart, ExpressionPart, IdentityPart
from .topology import NOSE_BRIDGE, NOSE_TIP
from .train import load_checkpoint

OPSET = 17


def _export(module: torch.nn.Module, args: tuple, path: Path, inputs: list[str], outputs: list[str]) -> None:
    module.eval()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript exporter's deprecation notice
        torch.onnx.export(module, args, str(path), dynamo=False, opset_version=OPSET, input_names=inputs,
                          output_names=outputs, dynamic_axes={n: {0: "batch"} for n in inputs + outputs})


def _check(path: Path, module: torch.nn.Module, feeds: dict[str, np.ndarray]) -> float:
    import onnxruntime as ort

    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    got = sess.run(None, feeds)[0]
    with torch.no_grad():
        want = module(*[torch.from_numpy(v) for v in feeds.values()]).numpy()
    return float(np.max(np.abs(got - want)))


def export(ckpt_path: Path, out: Path, batch: int = 5, seed: int = 0) -> dict:
    cfg, face, lm, ckpt = load_checkpoint(ckpt_path)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    n3 = 3 * face.n_vertices
    ref = face.reference.numpy()
    feeds = {
        "identity_encoder": {"neutral": (ref + rng.normal(0, 0.2, (batch, n3))).astype(np.float32)},
        "expression_encoder": {"weights": rng.uniform(0, 1, (batch, 52)).astype(np.float32)},
        "decoder": {"z_id": rng.normal(0, 1, (batch, cfg.n_id)).astype(np.float32),
                    "z_exp": rng.normal(0, 1, (batch, cfg.n_exp)).astype(np.float32)},
    }
    parts = {"identity_encoder": (IdentityPart(face), ["z_id"]),
             "expression_encoder": (ExpressionPart(face), ["z_exp"]),
             "decoder": (DecoderPart(face), ["vertices"])}
    if lm is not None:
        from .landmarks import landmark_inputs

        mesh = torch.as_tensor(ref.reshape(1, -1, 3)).repeat(batch, 1, 1)
        feeds["landmark_model"] = {"landmarks": landmark_inputs(mesh + 0.05 * torch.randn(mesh.shape)).numpy()}
        parts["landmark_model"] = (lm, ["z_exp"])
    files = {}
    for name, (module, outs) in parts.items():
        path = out / f"{name}.onnx"
        args = tuple(torch.from_numpy(v) for v in feeds[name].values())
        _export(module, args, path, list(feeds[name]), outs)
        err = _check(path, module, feeds[name])
        files[name] = {"file": path.name, "sha256": hashlib.sha256(path.read_bytes()).hexdigest(),
                       "bytes": path.stat().st_size, "inputs": list(feeds[name]), "outputs": outs,
                       "max_abs_diff_vs_torch": err}
    tris = ckpt.get("triangles")
    meta = {
        "format": "mimic.vae-onnx",
        "version": 1,
        "preset": cfg.preset,
        "n_id": cfg.n_id,
        "n_exp": cfg.n_exp,
        "n_vertices": face.n_vertices,
        "units": "cm",
        "blendshape_names": list(BLENDSHAPE_NAMES),
        "ignored_blendshapes": ["_neutral"],
        "landmark_normalisation": {"origin": NOSE_TIP, "unit_length": [NOSE_TIP, NOSE_BRIDGE], "y": "up",
                                   "landmarks": 468},
        "reference": [round(float(x), 6) for x in ref],
        "triangles": None if tris is None else [int(i) for i in np.asarray(tris).reshape(-1)],
        "models": files,
        "data": ckpt["data"],
        "config": ckpt["config"],
    }
    (out / "vae.json").write_text(json.dumps(meta))
    return meta


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.vae.export", description=__doc__.split("\n\n")[0])
    ap.add_argument("checkpoint", type=Path)
    ap.add_argument("--out", type=Path, help="default: <checkpoint folder>/onnx")
    ap.add_argument("--tolerance", type=float, default=1e-4, help="max |onnxruntime − PyTorch| allowed")
    args = ap.parse_args(argv)
    out = args.out or args.checkpoint.parent / "onnx"
    meta = export(args.checkpoint, out)
    worst = 0.0
    for name, f in meta["models"].items():
        worst = max(worst, f["max_abs_diff_vs_torch"])
        print(f"{out / f['file']}  {f['bytes'] / 1024:.0f} KiB  max |ort − torch| = {f['max_abs_diff_vs_torch']:.2e}")
    print(f"{out / 'vae.json'}")
    if worst > args.tolerance:
        print(f"error: onnxruntime differs from PyTorch by {worst:.2e} > {args.tolerance:.0e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
