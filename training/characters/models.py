"""The character networks as the retargeting uses them: trained on every key pose of every
character given (the held-out measurements are training.characters.train's), cached in
.cache/characters/networks/ under a key of the databases, the face-api model, the settings and
this code, so the same databases always give the same networks without training them twice.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .database import DATABASE_DIR, CharacterDatabase
from .features import MODEL_PATH, hcnn_outputs

#: Bump when the networks or their training change.
MODELS_VERSION = 1
HEAD_EPOCHS = 60
CNN_EPOCHS = 10


@dataclass
class CharacterNetworks:
    head: object  # networks.SharedHead
    mean: np.ndarray
    std: np.ndarray
    cnn: object  # networks.CharacterCNN

    def expression_features(self, faceapi_features: np.ndarray) -> np.ndarray:
        """FC6 of the shared network: the feature space human frames and renders share."""
        from .networks import predict

        return predict(self.head, (faceapi_features - self.mean) / self.std)[1]

    def shared_probabilities(self, faceapi_features: np.ndarray) -> np.ndarray:
        from .networks import predict

        return predict(self.head, (faceapi_features - self.mean) / self.std)[0]

    def read_crops(self, crops_rgb: np.ndarray) -> np.ndarray:
        """The character CNN's probabilities (CANONICAL_LABELS order) for 112 px RGB crops."""
        from .networks import ccnn_inputs, predict

        return predict(self.cnn, ccnn_inputs(crops_rgb))[0]


def _key(dbs: list[CharacterDatabase], seed: int) -> str:
    code = "".join((Path(__file__).parent / f).read_text() for f in ("networks.py", "models.py"))
    doc = {"v": MODELS_VERSION, "dbs": [db.manifest["key"] for db in dbs], "seed": seed, "model": hashlib.sha256(MODEL_PATH.read_bytes()).hexdigest(),
           "epochs": [HEAD_EPOCHS, CNN_EPOCHS], "code": hashlib.sha256(code.encode()).hexdigest()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:24]


def character_networks(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print) -> CharacterNetworks:
    import torch

    from .networks import CharacterCNN, SharedHead, ccnn_inputs, train_classifier

    path = Path(cache_dir) / f"{_key(dbs, seed)}.pt"
    head, cnn = SharedHead(), CharacterCNN()
    if path.is_file():
        state = torch.load(path, weights_only=False)
        head.load_state_dict(state["head"])
        cnn.load_state_dict(state["cnn"])
        return CharacterNetworks(head.eval(), state["mean"], state["std"], cnn.eval())
    feats, labels, images = [], [], []
    for db in dbs:
        y = db.label_indices()
        key = np.flatnonzero(y >= 0)
        feats.append(hcnn_outputs(db, log=log)[0][key])
        labels.append(y[key])
        images.append(ccnn_inputs(db.crops(key)))
    x, y = np.concatenate(feats), np.concatenate(labels)
    mean, std = x.mean(0), x.std(0) + 1e-6
    log(f"training the shared network on {len(y)} key poses of {', '.join(db.character for db in dbs)}")
    train_classifier(head, (x - mean) / std, y, epochs=HEAD_EPOCHS, seed=seed)
    log("training the character CNN")
    train_classifier(cnn, np.concatenate(images), y, epochs=CNN_EPOCHS, seed=seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save({"head": head.state_dict(), "cnn": cnn.state_dict(), "mean": mean, "std": std}, tmp)
    tmp.replace(path)
    return CharacterNetworks(head.eval(), mean, std, cnn.eval())
