"""Back end of ``npm run rig:train`` (issue 14 items 1–2): train each shipped character's light rig
regressor on the performers' recordings and report its error on recordings it never saw.

    python -m training.characters.train_regressor --analyses MAP.json --train A.mp4,B.mp4 \
        --heldout C.mp4,D.mp4 [--character pip|grumbold|fennick|all] [--out models/rigs]

MAP.json maps each media path to its cached browser analysis (scripts/rig-train.mjs makes them).
The error is the mean absolute difference, in control units (0..1), between the regressor's output
and the retrieval target (§3.2's pick) on the held-out frames; "retrieval jitter" / "regressor
jitter" are the mean frame-to-frame change of the controls on the held-out recordings, the raw
retrieval target's and the regressor's (before One Euro, which the app applies to both).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from .regressor import PackView, RegressorError, export_onnx, forward, inputs, read_regressor, recording_frames, retrieval_targets, train, write_regressor
from .ship import OUT_DIR as PACK_DIR, ROOT, SHIPPED, SUMS_FILE, sha256

COMMAND = "npm run rig:train"
#: Committed like the packs (setup checks SHA256SUMS and copies the folder to public/models/rigs).
OUT_DIR = ROOT / "models" / "rigs"


def _frames(media: list[str], analyses: dict[str, str]):
    from .regressor import Frames

    missing = [m for m in media if m not in analyses]
    if missing:
        raise RegressorError(f"no analysis for {', '.join(missing)}; run {COMMAND}")
    return Frames.concat([recording_frames(Path(analyses[m]), m) for m in media])


def _jitter(values: np.ndarray, sources: list[str]) -> float:
    steps = [np.abs(np.diff(values[[i for i, s in enumerate(sources) if s == src]], axis=0)).mean()
             for src in dict.fromkeys(sources) if sources.count(src) > 1]
    return float(np.mean(steps)) if steps else 0.0


def _relative(paths: list[str]) -> list[str]:
    # The report is committed: paths inside the checkout, not this machine's.
    out = set()
    for p in paths:
        try:
            out.add(Path(p).resolve().relative_to(ROOT.resolve()).as_posix())
        except ValueError:
            out.add(Path(p).name)
    return sorted(out)


def train_character(character: str, train_frames, heldout_frames, out: Path, packs: Path = PACK_DIR, seed: int = 0, epochs: int = 150,
                    log=print) -> dict:
    pack = PackView.load(packs / f"{character}.pack.json")
    x_train = inputs(pack, train_frames)
    y_train, _ = retrieval_targets(pack, train_frames)
    x_held = inputs(pack, heldout_frames)
    y_held, _ = retrieval_targets(pack, heldout_frames)
    log(f"{character}: {len(x_train)} training frames, {len(x_held)} held-out frames, {len(pack.control_names)} controls")
    t0 = time.perf_counter()
    trained = train(x_train, y_train, seed=seed, epochs=epochs, log=log)
    seconds = time.perf_counter() - t0
    pred = forward(trained.layers, x_held)
    t1 = time.perf_counter()
    for _ in range(20):
        for row in x_held[:50]:
            forward(trained.layers, row[None])
    per_frame_ms = (time.perf_counter() - t1) / (20 * min(50, len(x_held))) * 1000
    report = {
        "seed": seed, "epochs": epochs, "trainSeconds": round(seconds, 1),
        "trainFrames": len(x_train), "heldoutFrames": len(x_held),
        "trainMedia": _relative(train_frames.source), "heldoutMedia": _relative(heldout_frames.source),
        "trainMae": round(trained.train_mae, 4),
        "heldoutMae": round(float(np.abs(pred - y_held).mean()), 4),
        "heldoutMaePerControl": {n: round(float(v), 4) for n, v in zip(pack.control_names, np.abs(pred - y_held).mean(0))},
        # What a constant guess (the training targets' mean) would score: the floor the network must beat.
        "heldoutMaeOfMean": round(float(np.abs(y_train.mean(0) - y_held).mean()), 4),
        "retrievalJitter": round(_jitter(y_held, heldout_frames.source), 4),
        "regressorJitter": round(_jitter(pred, heldout_frames.source), 4),
        "numpyMsPerFrame": round(per_frame_ms, 4),
    }
    write_regressor(out, pack, trained, report)
    onnx_path = out / f"{character}.regressor.onnx"
    report["onnxMaxAbsDiff"] = export_onnx(trained.layers, onnx_path)
    if report["onnxMaxAbsDiff"] > 1e-4:
        raise RegressorError(f"{onnx_path}: onnxruntime differs from the reference by {report['onnxMaxAbsDiff']:.2g}")
    write_regressor(out, pack, trained, report)  # again, with the ONNX check in the report
    log(f"  held-out MAE {report['heldoutMae']:.4f} (constant guess {report['heldoutMaeOfMean']:.4f}); "
        f"jitter retrieval {report['retrievalJitter']:.4f} → regressor {report['regressorJitter']:.4f}; ONNX Δ {report['onnxMaxAbsDiff']:.1e}")
    return report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.characters.train_regressor")
    p.add_argument("--analyses", type=Path, required=True)
    p.add_argument("--train", required=True, help="comma-separated media paths to train on")
    p.add_argument("--heldout", required=True, help="comma-separated media paths to report the error on")
    p.add_argument("--character", default="all")
    p.add_argument("--out", type=Path, default=OUT_DIR)
    p.add_argument("--packs", type=Path, default=PACK_DIR)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--epochs", type=int, default=150)
    p.add_argument("--json", type=Path, default=None)
    args = p.parse_args(argv)
    characters = list(SHIPPED) if args.character == "all" else [args.character]
    try:
        analyses = json.loads(args.analyses.read_text())
        train_media, held_media = args.train.split(","), args.heldout.split(",")
        overlap = sorted(set(train_media) & set(held_media))
        if overlap:
            raise RegressorError(f"{', '.join(overlap)} is both trained on and held out")
        tr, ho = _frames(train_media, analyses), _frames(held_media, analyses)
        args.out.mkdir(parents=True, exist_ok=True)
        reports = {c: train_character(c, tr, ho, args.out, args.packs, seed=args.seed, epochs=args.epochs, log=lambda s: print(s, file=sys.stderr))
                   for c in characters}
        for c in characters:
            read_regressor(args.out / f"{c}.regressor.json")  # what shipped reads back
        written = sorted(p.name for p in args.out.iterdir() if p.is_file() and ".regressor." in p.name)
        (args.out / SUMS_FILE).write_text("".join(f"{sha256(args.out / n)}  {n}\n" for n in written))
        if args.json:
            args.json.write_text(json.dumps(reports, indent=2) + "\n")
        print(json.dumps({c: {k: r[k] for k in ("heldoutMae", "heldoutMaeOfMean", "retrievalJitter", "regressorJitter")} for c, r in reports.items()}))
    except RegressorError as e:
        print(f"rig:train: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
