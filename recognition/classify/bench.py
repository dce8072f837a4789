"""Training-time benchmark: 10 expressions + neutral × 45 frames, HMM fit included.

Two cases, both printed:

* ``d=100``: 100-d synthetic clusters (geometric-sized; no input transform, the SVMs act on the
  standardised features);
* ``hog+lbp``: ``--dims`` (default 17631 = the `hog` + `lbp` blocks) synthetic values under the
  schema ``v1:hog+lbp``, so training runs what the app runs on appearance features: eq. 6-8 region
  selection over the 450 regions, standardisation, PCA, then the SVMs on the projection. Only
  some regions carry the expression (like a face, where most of the crop does not move).

Run: ``.venv/bin/python -m recognition.classify.bench [--dims N] [--repeats R]``. The bar is ≤ 2 s
wall on 2 cores for each case. On a machine busy with other work, OpenBLAS's threads can make
small matrix products many times slower; ``OPENBLAS_NUM_THREADS=1`` shows the undisturbed cost.
The CPU seconds of the process (one BLAS thread) are printed too: on a shared machine they move
far less with the load than the wall time, so they are what to compare between two versions.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from .synthetic import cluster_centres, demonstrations
from .train import LabelledRecording, TrainConfig, feature_layout, train_expression_model

LABELS = ("neutral", *(f"expr{i}" for i in range(10)))
FRAMES = 45


def appearance_recordings(dims: int, seed: int = 1) -> tuple[list[LabelledRecording], str]:
    """Synthetic recordings with the hog+lbp layout when ``dims`` matches it (else a plain schema):
    a random 15 % of the regions differ between labels, the rest is label-independent noise."""
    schema = "v1:hog+lbp"
    rng = np.random.default_rng(seed)
    centres = np.zeros((len(LABELS), dims))
    layout = feature_layout(schema, dims)
    if layout is None:
        schema = f"bench-{dims}"
        centres = cluster_centres(len(LABELS), dims, seed=seed)
    else:
        from .train import _region_groups

        groups, _ = _region_groups(layout)
        informative = np.concatenate([groups[j] for j in np.flatnonzero(rng.random(len(groups)) < 0.15)])
        c = cluster_centres(len(LABELS), informative.size, seed=seed)
        centres[:, informative] = c
    recs = demonstrations(centres, LABELS, frames=FRAMES, noise=1.0, seed=seed + 1)
    return recs, schema


def _time(recs: list[LabelledRecording], schema: str, repeats: int) -> tuple[float, float, float, object]:
    """(best wall s, worst wall s, best CPU s of this process, model)."""
    train_expression_model(recs, feature_schema=schema, config=TrainConfig(cv_folds=2, sweeps=1))  # warm-up
    times, cpu = [], []
    model = None
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        model = train_expression_model(recs, feature_schema=schema)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return min(times), max(times), min(cpu), model


def _line(name: str, best: float, worst: float, cpu: float, model) -> str:
    k = int(model.svm_start[-1])
    tw = model.trained_with
    t = model.transform
    shape = f"d={model.n_features}"
    if t is not None and t.selected is not None:
        shape += f" -> {t.n_selected} selected"
    if t is not None and t.components is not None:
        shape += f" -> {t.n_outputs} PCA values"
    return (
        f"{name}: {len(LABELS)} labels x {FRAMES} frames, {shape}, {k} SVMs, cv_folds={tw['cvFolds']}: "
        f"best {best:.3f} s, worst {worst:.3f} s, CPU {cpu:.3f} s "
        f"(cv {tw['cvObjective']} {tw['cvScore']:.3f}, at start {tw['cvScoreAtStart']:.3f})"
    )


SINGLE_THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def main(argv: list[str] | None = None) -> None:
    """Print the wall time of one full training per case (best of ``--repeats``, after one warm-up)."""
    # Measure what the server's training workers run: one BLAS thread (server/training.py sets it;
    # numpy is already loaded here, so the setting needs a fresh interpreter).
    if argv is None and any(v not in os.environ for v in SINGLE_THREAD_ENV):
        env = {**os.environ, **{v: os.environ.get(v, "1") for v in SINGLE_THREAD_ENV}}
        os.execve(sys.executable, [sys.executable, "-m", "recognition.classify.bench", *sys.argv[1:]], env)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dims", type=int, default=17631, help="width of the appearance case (17631 = hog + lbp)")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    centres = cluster_centres(len(LABELS), 100, seed=1)
    recs = demonstrations(centres, LABELS, frames=FRAMES, noise=1.0, seed=2)
    print(_line("d=100 (geometric-sized)", *_time(recs, "bench", args.repeats)), flush=True)
    recs, schema = appearance_recordings(args.dims)
    print(_line(f"{schema} (appearance)", *_time(recs, schema, args.repeats)), flush=True)


if __name__ == "__main__":
    main()
