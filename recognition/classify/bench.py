"""Training-time benchmark: 10 expressions + neutral × 45 frames, 100-d features, HMM fit included.

Run: ``.venv/bin/python -m recognition.classify.bench``. The bar is ≤ 2 s wall on 2 cores.
"""

from __future__ import annotations

import time

from .synthetic import cluster_centres, demonstrations
from .train import TrainConfig, train_expression_model


def main() -> None:
    """Print the wall time of one full training (best of 3, after one warm-up)."""
    labels = ("neutral", *(f"expr{i}" for i in range(10)))
    centres = cluster_centres(len(labels), 100, seed=1)
    recs = demonstrations(centres, labels, frames=45, noise=1.0, seed=2)
    train_expression_model(recs, feature_schema="bench", config=TrainConfig(cv_folds=2, sweeps=1))  # warm-up
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        model = train_expression_model(recs, feature_schema="bench")
        times.append(time.perf_counter() - t0)
    k = int(model.svm_start[-1])
    print(
        f"train_expression_model: {len(labels)} labels x 45 frames, d=100, {k} SVMs, "
        f"cv_folds={model.trained_with['cvFolds']}: best {min(times):.3f} s, worst {max(times):.3f} s "
        f"(cv {model.trained_with['cvObjective']} {model.trained_with['cvScore']:.3f}, "
        f"at start {model.trained_with['cvScoreAtStart']:.3f})"
    )


if __name__ == "__main__":
    main()
