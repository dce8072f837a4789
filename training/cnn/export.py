"""Export a trained CNN / r-CNN checkpoint to ONNX, check it, and write test vectors for the browser.

Usage:
    python -m training.cnn.export CKPT --out model.onnx [--vectors tests/vectors/cnn_tiny.v1.json]
        [--opset 17] [--tolerance 1e-4] [--no-embed-model] [--install [DATA_DIR] [--name NAME]]

--install copies the checked network and a sidecar (common.model_install) into the data folder's
canonical-models/ (default: $MIMIC_DATA_DIR or ./data), where the app's Settings → Tracking →
Canonical expressions lists it. Only the plain CNN (the r-CNN needs HoG + LBP as a second input,
which the browser's canonical worker does not compute).

Graph: input ``image`` float32 (N, 1, S, S), grey pixels / 255 (the 100 x 100 normalised crop for
the tiny and seed000 presets), N dynamic; the r-CNN adds ``handcrafted`` float32 (N, D), the raw
HoG + LBP features of the 100 x 100 crop (the PCA is inside the graph). Outputs ``logits`` and
``probabilities`` (softmax), (N, 7), in labels.CANONICAL_LABELS order. The model's config, labels and
input description are stored as ONNX metadata (``mimic.cnn``, JSON).

Checks: onnx.checker.check_model(full_check=True); onnxruntime (CPU) against PyTorch on the vector
inputs plus a random batch of 8: the max abs difference of logits and probabilities is printed and
must be below --tolerance, else the command fails (exit 1).

Vectors file (format mimic.cnn-vectors v1): a few inputs (uint8 pixels, row-major; the graph input
is pixels / 255) with the PyTorch outputs, and the tolerance a JS test should use with
onnxruntime-web (`tolerance.abs`, looser than the CPU check because the wasm backend's kernels
differ; `measured_ort_cpu_max_abs_diff` is what onnxruntime CPU gave). The ONNX model itself is
embedded (`model_onnx_b64`, its SHA-256 in `model_sha256`) unless --no-embed-model, so the file is
self-contained; `inputs` / `outputs` give each graph tensor's name, a case's `shape` and the graph's
`dims` (`batch` symbolic); `provenance` records the command, library versions, the config and what the
checkpoint was trained on. Nothing time- or machine-dependent is written, so a rerun with the same
seed and library versions gives the same file.
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import json
import os
import platform
import shlex
import sys
import warnings
from pathlib import Path

import numpy as np
import torch

from .checkpoint import load_checkpoint
from .labels import CANONICAL_LABELS

VECTORS_FORMAT = "mimic.cnn-vectors"
VECTORS_VERSION = 1
JS_TOLERANCE = 1e-3


class _WithSoftmax(torch.nn.Module):
    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, *inputs):
        logits = self.model(*inputs)
        return logits, torch.softmax(logits, dim=1)


def vector_images(cfg, n: int = 4) -> np.ndarray:
    """(n, S, S) uint8 inputs: generated expression crops (joy, surprise, anger, neutral ...)."""
    from .datasets import resize_square
    from .synthetic import RECIPES, render

    names = ["joy", "surprise", "anger", "neutral", "sadness", "fear", "disgust"]
    imgs = [render(RECIPES[names[i % len(names)]]) for i in range(n)]
    return np.stack([resize_square(i, cfg.input_size) for i in imgs])


def _graph_dims(values) -> dict:
    """{name: [dim, ...]} of ONNX graph inputs / outputs, symbolic dims as their names."""
    return {v.name: [d.dim_param if d.dim_param else int(d.dim_value) for d in v.type.tensor_type.shape.dim]
            for v in values}


def export(ckpt_path, out, vectors=None, opset: int = 17, tolerance: float = 1e-4, n_vectors: int = 4,
           log=print, embed_model: bool = True, command: str | None = None) -> dict:
    """Export, check and compare; returns {'max_abs_diff': ..., 'onnx': path, 'vectors': path|None}.

    `command` (the command line that produced the vectors) goes into the vectors' provenance."""
    import onnx
    import onnxruntime as ort

    model, cfg, ckpt = load_checkpoint(ckpt_path)
    rcnn = ckpt["kind"] == "rcnn"
    s = cfg.input_size
    wrapped = _WithSoftmax(model).eval()
    input_names = ["image"] + (["handcrafted"] if rcnn else [])
    dummy = (torch.zeros(1, 1, s, s),) + ((torch.zeros(1, model.handcrafted_dim),) if rcnn else ())
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript exporter's deprecation notice
        torch.onnx.export(wrapped, dummy, str(out), dynamo=False, opset_version=opset, input_names=input_names,
                          output_names=["logits", "probabilities"],
                          dynamic_axes={n: {0: "batch"} for n in input_names + ["logits", "probabilities"]})
    proto = onnx.load(str(out))
    meta = {"labels": list(CANONICAL_LABELS), "kind": ckpt["kind"], "config": cfg.to_dict(),
            "input": f"image: float32 (N, 1, {s}, {s}) = grey / 255" + (
                f"; handcrafted: float32 (N, {model.handcrafted_dim}) = {'+'.join(cfg.handcrafted_blocks)} "
                "of the 100 x 100 crop" if rcnn else "")}
    proto.metadata_props.add(key="mimic.cnn", value=json.dumps(meta))
    onnx.save(proto, str(out))
    onnx.checker.check_model(str(out), full_check=True)
    dims_in, dims_out = _graph_dims(proto.graph.input), _graph_dims(proto.graph.output)
    log(f"{out}: ONNX checker passed (opset {opset}, {out.stat().st_size / 1024:.1f} KiB)")

    imgs = vector_images(cfg, n_vectors)
    rng = np.random.default_rng(0)
    batches = [imgs, rng.integers(0, 256, size=(8, s, s), dtype=np.uint8)]
    sess = ort.InferenceSession(str(out), providers=["CPUExecutionProvider"])
    diff = 0.0
    results = []
    for b in batches:
        feeds = {"image": (b.astype(np.float32) / 255.0)[:, None]}
        if rcnn:
            from .handcrafted import handcrafted_features

            feeds["handcrafted"] = handcrafted_features(b, cfg)
        with torch.no_grad():
            ref = [t.numpy() for t in wrapped(*(torch.from_numpy(feeds[n]) for n in input_names))]
        got = sess.run(["logits", "probabilities"], feeds)
        diff = max(diff, *(float(np.abs(r - g).max()) for r, g in zip(ref, got)))
        results.append((feeds, ref))
    log(f"onnxruntime {ort.__version__} vs PyTorch {torch.__version__}: max abs diff {diff:.3g} "
        f"(tolerance {tolerance:g})")
    if not diff < tolerance:
        raise AssertionError(f"onnxruntime differs from PyTorch by {diff:.3g} >= {tolerance:g}")

    vec_path = None
    if vectors is not None:
        feeds, (logits, probs) = results[0]
        cases = []
        for i in range(len(imgs)):
            case = {"pixels_u8": imgs[i].reshape(-1).tolist(),
                    "expected_logits": [round(float(v), 7) for v in logits[i]],
                    "expected_probabilities": [round(float(v), 7) for v in probs[i]],
                    "expected_label": CANONICAL_LABELS[int(np.argmax(logits[i]))]}
            if rcnn:
                case["handcrafted"] = [round(float(v), 7) for v in feeds["handcrafted"][i]]
            cases.append(case)
        model_bytes = out.read_bytes()
        n_labels = len(CANONICAL_LABELS)
        provenance = {
            "command": command, "generator": "training.cnn.export",
            "versions": {"python": platform.python_version(), "torch": torch.__version__, "onnx": onnx.__version__,
                         "onnxruntime": ort.__version__, "numpy": np.__version__},
            "opset": opset, "exporter": "torch.onnx.export (TorchScript, dynamo=False)",
            "checkpoint": {"file": Path(ckpt_path).name, "epoch": ckpt.get("epoch"), "data": ckpt.get("data"),
                           "metrics": {k: v for k, v in (ckpt.get("metrics") or {}).items() if k != "seconds"}},
            "config": cfg.to_dict(),
            "case_images": "training.cnn.synthetic.render of the recipes " + ", ".join(
                ["joy", "surprise", "anger", "neutral", "sadness", "fear", "disgust"][:len(imgs)]),
        }
        doc = {"format": VECTORS_FORMAT, "version": VECTORS_VERSION, "generator": "python -m training.cnn.export",
               "model_file": out.name, "model_sha256": hashlib.sha256(model_bytes).hexdigest(),
               "model_bytes": len(model_bytes),
               "kind": ckpt["kind"], "preset": cfg.preset, "labels": list(CANONICAL_LABELS),
               "inputs": {"image": {"shape": [1, 1, s, s], "dims": dims_in["image"], "dtype": "float32",
                                    "from": "pixels_u8 / 255, row-major"}}
               | ({"handcrafted": {"shape": [1, model.handcrafted_dim], "dims": dims_in["handcrafted"],
                                   "dtype": "float32", "from": "handcrafted"}} if rcnn else {}),
               "outputs": {n: {"shape": [1, n_labels], "dims": dims_out[n], "dtype": "float32",
                               "expected": f"expected_{n}"} for n in ("logits", "probabilities")},
               "tolerance": {"abs": JS_TOLERANCE}, "measured_ort_cpu_max_abs_diff": diff,
               "provenance": provenance, "cases": cases}
        if embed_model:
            doc["model_onnx_b64"] = base64.b64encode(model_bytes).decode("ascii")
        vec_path = Path(vectors)
        vec_path.parent.mkdir(parents=True, exist_ok=True)
        vec_path.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
        log(f"{vec_path}: {len(cases)} cases")
    return {"max_abs_diff": diff, "onnx": str(out), "vectors": None if vec_path is None else str(vec_path)}


def install(onnx_path: Path, data_dir: Path, name: str | None = None, log=print) -> Path:
    """Copy an exported plain-CNN network and its sidecar into ``data_dir``/canonical-models."""
    import onnx

    from common.model_install import install_model

    proto = onnx.load(str(onnx_path))
    meta = next((json.loads(p.value) for p in proto.metadata_props if p.key == "mimic.cnn"), None)
    if meta is None:
        raise ValueError(f"{onnx_path} has no mimic.cnn metadata: export it with python -m training.cnn.export")
    if meta["kind"] != "cnn":
        raise ValueError(f"{onnx_path} is an {meta['kind']}: the app runs plain CNNs only (the r-CNN needs HoG + LBP input)")
    s = int(meta["config"]["input_size"])
    model_id = "".join(c if c.isalnum() or c in "._-" else "-" for c in onnx_path.stem)[:64].lstrip("._-") or "cnn"
    sidecar = {
        "format": "mimic.canonical-model", "version": 1, "id": model_id, "name": name or model_id,
        "file": f"{model_id}.onnx", "labels": list(meta["labels"]), "output": "probabilities",
        "input": {"name": "image", "shape": ["batch", 1, s, s], "layout": "NCHW", "range": "grey / 255",
                  "crop": "aligned"},
        "kind": meta["kind"], "config": meta["config"],
    }
    path = install_model(Path(data_dir), onnx_path.read_bytes(), sidecar)
    log(f"installed {path} (id {model_id}): choose it in Settings -> Tracking -> Canonical expressions")
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.cnn.export", description=__doc__.split("\n")[0])
    ap.add_argument("checkpoint", type=Path)
    ap.add_argument("--out", type=Path, required=True, help="the .onnx file to write")
    ap.add_argument("--vectors", type=Path, help="also write test vectors (JSON) here")
    ap.add_argument("--opset", type=int, default=17)
    ap.add_argument("--tolerance", type=float, default=1e-4, help="onnxruntime vs PyTorch max abs diff")
    ap.add_argument("--n-vectors", type=int, default=4)
    ap.add_argument("--no-embed-model", action="store_true", help="leave the ONNX model out of the vectors")
    ap.add_argument("--install", nargs="?", type=Path, const=Path(os.environ.get("MIMIC_DATA_DIR", "data")), default=None,
                    metavar="DATA_DIR", help="also install it for the app (default data folder: $MIMIC_DATA_DIR or ./data)")
    ap.add_argument("--name", help="the name the settings show (default: the file name)")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    command = "python -m training.cnn.export " + shlex.join(sys.argv[1:] if argv is None else argv)
    try:
        export(args.checkpoint, args.out, args.vectors, args.opset, args.tolerance, args.n_vectors,
               embed_model=not args.no_embed_model, command=command)
        if args.install is not None:
            install(args.out, args.install, args.name)
    except (AssertionError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
