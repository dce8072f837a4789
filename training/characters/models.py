"""The character networks as the retargeting uses them: trained on every key pose of every
character given plus the user's relabels (training.characters.labels; the held-out measurements
are training.characters.train's), cached in .cache/characters/networks/ under a key of the
databases, the relabels applied, the face-api model, the settings and this code, so the same
databases and labels always give the same networks without training them twice, and a relabel
retrains.

``relabels`` (character → {entry: expression}) says which relabels to apply; left out, each
database's are read from ``data_dir`` (default: the data folder, common.character_labels).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .database import DATABASE_DIR, CharacterDatabase
from .features import MODEL_PATH, hcnn_outputs
from .labels import training_labels, user_relabels

#: Bump when the networks or their training change.
MODELS_VERSION = 2
HEAD_EPOCHS = 60
CNN_EPOCHS = 10


@dataclass
class CharacterNetworks:
    head: object  # networks.SharedHead
    mean: np.ndarray
    std: np.ndarray
    cnn: object  # networks.CharacterCNN
    #: The cache keys they were stored under ("head", "cnn"): what a shipped pack names.
    keys: dict = field(default_factory=dict)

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


Relabels = dict[str, dict[int, str]]


def applied_relabels(dbs: list[CharacterDatabase], relabels: Relabels | None = None, data_dir: Path | None = None) -> Relabels:
    """The relabels training applies to each of `dbs` (given, or read from `data_dir`)."""
    if relabels is None:
        return {db.character: user_relabels(db, data_dir) for db in dbs}
    return {db.character: dict(relabels.get(db.character, {})) for db in dbs}


def cache_key(dbs: list[CharacterDatabase], seed: int, part: str, relabels: Relabels) -> str:
    """The key a network trained on `dbs` with `relabels` is cached under."""
    code = "".join((Path(__file__).parent / f).read_text() for f in ("networks.py", "models.py", "labels.py"))
    doc = {"v": MODELS_VERSION, "part": part, "dbs": [db.manifest["key"] for db in dbs], "seed": seed, "model": hashlib.sha256(MODEL_PATH.read_bytes()).hexdigest(),
           "relabels": [sorted([int(i), v] for i, v in relabels.get(db.character, {}).items()) for db in dbs],
           "epochs": [HEAD_EPOCHS, CNN_EPOCHS], "code": hashlib.sha256(code.encode()).hexdigest()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True).encode()).hexdigest()[:24]


def _labelled(dbs: list[CharacterDatabase], relabels: Relabels):
    """(db, entries, labels) of what each database trains on: its key poses and relabelled entries."""
    for db in dbs:
        y = training_labels(db, relabels.get(db.character, {}))
        idx = np.flatnonzero(y >= 0)
        yield db, idx, y[idx]


def _head(dbs, seed, cache_dir, log, relabels: Relabels):
    import torch

    from .networks import SharedHead, train_classifier

    key = cache_key(dbs, seed, "head", relabels)
    path = Path(cache_dir) / f"head-{key}.pt"
    head = SharedHead()
    if path.is_file():
        state = torch.load(path, weights_only=False)
        head.load_state_dict(state["head"])
        return head.eval(), state["mean"], state["std"], key
    parts = list(_labelled(dbs, relabels))
    x = np.concatenate([hcnn_outputs(db, log=log)[0][idx] for db, idx, _ in parts])
    y = np.concatenate([labels for _, _, labels in parts])
    mean, std = x.mean(0), x.std(0) + 1e-6
    n_relabels = sum(len(v) for v in relabels.values())
    log(f"training the shared network on {len(y)} labelled entries of {', '.join(db.character for db in dbs)} ({n_relabels} relabelled by the user)")
    train_classifier(head, (x - mean) / std, y, epochs=HEAD_EPOCHS, seed=seed)
    _save(path, {"head": head.state_dict(), "mean": mean, "std": std})
    return head.eval(), mean, std, key


def shared_head(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print,
                relabels: Relabels | None = None, data_dir: Path | None = None):
    """(head, mean, std): the shared network trained on `dbs`' key poses and relabels (cached)."""
    return _head(dbs, seed, cache_dir, log, applied_relabels(dbs, relabels, data_dir))[:3]


def _cnn(dbs, seed, cache_dir, log, relabels: Relabels):
    import torch

    from .networks import CharacterCNN, ccnn_inputs, train_classifier

    key = cache_key(dbs, seed, "cnn", relabels)
    path = Path(cache_dir) / f"cnn-{key}.pt"
    cnn = CharacterCNN()
    if path.is_file():
        cnn.load_state_dict(torch.load(path, weights_only=False)["cnn"])
        return cnn.eval(), key
    parts = list(_labelled(dbs, relabels))
    images = np.concatenate([ccnn_inputs(db.crops(idx)) for db, idx, _ in parts])
    y = np.concatenate([labels for _, _, labels in parts])
    log(f"training the character CNN on {len(y)} labelled entries")
    train_classifier(cnn, images, y, epochs=CNN_EPOCHS, seed=seed)
    _save(path, {"cnn": cnn.state_dict()})
    return cnn.eval(), key


def character_cnn(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print,
                  relabels: Relabels | None = None, data_dir: Path | None = None):
    """The character CNN trained on `dbs`' key poses and relabels (cached)."""
    return _cnn(dbs, seed, cache_dir, log, applied_relabels(dbs, relabels, data_dir))[0]


def _save(path: Path, state: dict) -> None:
    import torch

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


def character_networks(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print,
                       relabels: Relabels | None = None, data_dir: Path | None = None) -> CharacterNetworks:
    relabels = applied_relabels(dbs, relabels, data_dir)
    head, mean, std, head_key = _head(dbs, seed, cache_dir, log, relabels)
    cnn, cnn_key = _cnn(dbs, seed, cache_dir, log, relabels)
    return CharacterNetworks(head, mean, std, cnn, {"head": head_key, "cnn": cnn_key})


def head_only(dbs: list[CharacterDatabase], seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", log=print,
              relabels: Relabels | None = None, data_dir: Path | None = None) -> CharacterNetworks:
    """The shared network alone (no character CNN): for features of a character it was not trained on."""
    head, mean, std, key = _head(dbs, seed, cache_dir, log, applied_relabels(dbs, relabels, data_dir))
    return CharacterNetworks(head, mean, std, None, {"head": key})
