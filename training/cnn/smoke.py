"""CI smoke run: train the tiny CNN on the generated set, export it to ONNX and check it.

Usage:
    python -m training.cnn.smoke [--out DIR] [--vectors PATH] [--rcnn]

Default DIR is .cache/cnn/smoke. Fails (exit 1) when the training loss did not fall, the ONNX
checker fails or onnxruntime differs from PyTorch by 1e-4 or more. Prints the wall time of each step.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

from .config import preset
from .export import export
from .synthetic import ROOT, make_synthetic
from .train import train


def smoke(out: Path, vectors: Path | None = None, rcnn: bool = False, n_per_class: int = 40, log=print,
          command: str | None = None) -> dict:
    t0 = time.monotonic()
    cfg = preset("tiny")
    ds = make_synthetic(n_per_class, seed=cfg.seed)
    t_data = time.monotonic() - t0
    summary = train(cfg, ds, out / "cnn", log=log)
    hist = json.loads((out / "cnn" / "history.json").read_text())
    if not hist[-1]["train_loss"] < hist[0]["train_loss"]:
        raise AssertionError(f"training loss did not fall: {hist[0]['train_loss']:.4f} -> {hist[-1]['train_loss']:.4f}")
    t_train = time.monotonic() - t0 - t_data
    ex = export(out / "cnn" / "best.pt", out / "cnn" / "model.onnx", vectors, log=log,
                command=command or "python -m training.cnn.smoke" + (f" --vectors {vectors}" if vectors else ""))
    result = {"data_s": round(t_data, 1), "train_s": round(t_train, 1),
              "first_train_loss": hist[0]["train_loss"], "last_train_loss": hist[-1]["train_loss"],
              "test_accuracy": summary["best"]["test"]["accuracy"], "onnx_max_abs_diff": ex["max_abs_diff"]}
    if rcnn:
        t1 = time.monotonic()
        train(cfg, ds, out / "rcnn", kind="rcnn", init=out / "cnn" / "best.pt", log=log)
        ex_r = export(out / "rcnn" / "best.pt", out / "rcnn" / "model.onnx", log=log)
        result |= {"rcnn_s": round(time.monotonic() - t1, 1), "rcnn_onnx_max_abs_diff": ex_r["max_abs_diff"]}
    result["total_s"] = round(time.monotonic() - t0, 1)
    log(json.dumps(result))
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.cnn.smoke", description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=ROOT / ".cache" / "cnn" / "smoke")
    ap.add_argument("--vectors", type=Path, help="also write the ONNX test vectors here")
    ap.add_argument("--rcnn", action="store_true", help="also train and export the tiny r-CNN")
    argv = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(argv)
    try:
        smoke(args.out, args.vectors, args.rcnn, command=" ".join(["python -m training.cnn.smoke", shlex.join(argv)]).strip())
    except AssertionError as e:
        print(f"smoke run failed: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
