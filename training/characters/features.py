"""The human expression network's view of a character database (seed 001 item 4): face-api's
FaceExpressionNet (models/canonical/face_expression.onnx, the canonical network the app runs),
its last hidden layer `features` (256 pooled conv activations, the `cnn` feature block) and its
7 probabilities for every crop. Computed with onnxruntime on CPU and cached beside the database,
keyed by the model's sha256 and the database's cache key.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from training.convert import faceapi as fa

from .database import CharacterDatabase

MODEL_PATH = fa.DEFAULT_OUT
BATCH = 128


def _sha(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def hcnn_outputs(db: CharacterDatabase, model_path: Path = MODEL_PATH, log=lambda s: None) -> tuple[np.ndarray, np.ndarray]:
    """(features (N, 256), probabilities (N, 7) in face-api's label order) for every entry."""
    import onnxruntime as ort

    cache = db.directory / f"hcnn-{_sha(model_path)[:12]}-{db.manifest['key'][:12]}.npz"
    if cache.is_file():
        with np.load(cache) as z:
            if len(z["features"]) == len(db):
                return z["features"], z["probabilities"]
    sess = ort.InferenceSession(str(model_path), providers=["CPUExecutionProvider"])
    feats, probs = [], []
    for i in range(0, len(db), BATCH):
        x = db.crops(range(i, min(len(db), i + BATCH))).astype(np.float32)
        p, f = sess.run([fa.OUTPUT_NAME, fa.FEATURES_NAME], {fa.INPUT_NAME: x})
        feats.append(f)
        probs.append(p)
        if (i // BATCH) % 10 == 9:
            log(f"{db.character}: face-api features {i + len(x)}/{len(db)}")
    features = np.concatenate(feats).astype(np.float32)
    probabilities = np.concatenate(probs).astype(np.float32)
    tmp = cache.with_suffix(".tmp.npz")
    np.savez(tmp, features=features, probabilities=probabilities)
    tmp.replace(cache)
    return features, probabilities
