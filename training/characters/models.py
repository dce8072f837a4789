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


def _key(dbs: list[CharacterDatabase], seed: int, part: str) -> str:
    code = "".join((Path(__file__).parent / f).read_text() for f in ("networks.py", "models.py"))
    doc = {"v": MODELS_VERSION, "part": part, "dbs": [db.manifest["key"] for db in dbs], "seed": seed, "model": hashlib.sha256(MODEL_PATH.read_bytes()).hexdigest(),
           "epochs": [HEAD_EPOCHS, CNN_EPOCHS], "code": hashlib.sha256(code.encode()).hexdigest()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:24]


def _key_poses(dbs: list[CharacterDatabase]):
    for db in dbs:
        y = db.label_indices()
        key = np.flatnonzero(y >= 0)
        yield db, key, y[key]


def shared_head(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print):
    """(head, mean, std): the shared network trained on `dbs`' key poses (cached)."""
    import torch

    from .networks import SharedHead, train_classifier

    path = Path(cache_dir) / f"head-{_key(dbs, seed, 'head')}.pt"
    head = SharedHead()
    if path.is_file():
        state = torch.load(path, weights_only=False)
        head.load_state_dict(state["head"])
        return head.eval(), state["mean"], state["std"]
    parts = list(_key_poses(dbs))
    x = np.concatenate([hcnn_outputs(db, log=log)[0][key] for db, key, _ in parts])
    y = np.concatenate([labels for _, _, labels in parts])
    mean, std = x.mean(0), x.std(0) + 1e-6
    log(f"training the shared network on {len(y)} key poses of {', '.join(db.character for db in dbs)}")
    train_classifier(head, (x - mean) / std, y, epochs=HEAD_EPOCHS, seed=seed)
    _save(path, {"head": head.state_dict(), "mean": mean, "std": std})
    return head.eval(), mean, std


def character_cnn(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print):
    """The character CNN trained on `dbs`' key poses (cached)."""
    import torch

    from .networks import CharacterCNN, ccnn_inputs, train_classifier

    path = Path(cache_dir) / f"cnn-{_key(dbs, seed, 'cnn')}.pt"
    cnn = CharacterCNN()
    if path.is_file():
        cnn.load_state_dict(torch.load(path, weights_only=False)["cnn"])
        return cnn.eval()
    parts = list(_key_poses(dbs))
    images = np.concatenate([ccnn_inputs(db.crops(key)) for db, key, _ in parts])
    y = np.concatenate([labels for _, _, labels in parts])
    log(f"training the character CNN on {len(y)} key poses")
    train_classifier(cnn, images, y, epochs=CNN_EPOCHS, seed=seed)
    _save(path, {"cnn": cnn.state_dict()})
    return cnn.eval()


def _save(path: Path, state: dict) -> None:
    import torch

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


def character_networks(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print) -> CharacterNetworks:
    head, mean, std = shared_head(dbs, seed, cache_dir, log)
    return CharacterNetworks(head, mean, std, character_cnn(dbs, seed, cache_dir, log))


def head_only(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print) -> CharacterNetworks:
    """The shared network alone (no character CNN): for features of a character it was not trained on."""
    head, mean, std = shared_head(dbs, seed, cache_dir, log)
    return CharacterNetworks(head, mean, std, None)
