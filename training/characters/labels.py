"""The labels of a character database's entries as training uses them and the app shows them
(docs/formats/retarget-pack.md): key poses carry their expression by construction, the user's
relabels (``<data folder>/characters/<character>/labels.json``, common.character_labels) win over
it, and every other entry is what the character CNN reads.

A relabelled random entry becomes a training example; a relabels file made for another database
(other seed, count or plan version) applies nothing.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from common.character_labels import default_data_dir, read_labels, relabels_for
from recognition.canonical.labels import CANONICAL_LABELS

from .database import CharacterDatabase

#: labelSource values of a pack, in index order.
LABEL_SOURCES = ("construction", "network", "user")
CONSTRUCTION, NETWORK, USER = range(3)


def plan_version(db: CharacterDatabase) -> int:
    """The version of the plan that made the database (its manifest's planVersion, else its format version)."""
    return int(db.manifest.get("planVersion", db.manifest["version"]))


def user_relabels(db: CharacterDatabase, data_dir: Path | None = None) -> dict[int, str]:
    """The user's relabels that apply to this database (entry → expression); {} when none.

    A damaged labels file raises common.character_labels.LabelsError naming it.
    """
    doc = read_labels(default_data_dir() if data_dir is None else Path(data_dir), db.character)
    # validate() keeps every index below the file's count, which relabels_for matches to this database's.
    return relabels_for(doc, db.manifest["seed"], db.manifest["count"], plan_version(db))


def training_labels(db: CharacterDatabase, relabels: dict[int, str]) -> np.ndarray:
    """Each entry's training label as a CANONICAL_LABELS index (-1 unlabelled): construction, then relabels over it."""
    y = db.label_indices().copy()
    for i, label in relabels.items():
        y[int(i)] = CANONICAL_LABELS.index(label)
    return y


def entry_labels(db: CharacterDatabase, network_reads: np.ndarray, relabels: dict[int, str]) -> tuple[np.ndarray, np.ndarray]:
    """(label, source) per entry, as the pack holds them: the user's relabel, else the construction
    label, else the character CNN's read (``network_reads``: a CANONICAL_LABELS index per entry, or
    its (N, 7) probabilities)."""
    reads = np.asarray(network_reads)
    if reads.ndim == 2:
        reads = reads.argmax(1)
    if reads.shape != (len(db),):
        raise ValueError(f"{db.character}: {reads.shape[0]} network reads for {len(db)} entries; read every entry of the database")
    construction = db.label_indices()
    labels = np.where(construction >= 0, construction, reads).astype(np.int64)
    sources = np.where(construction >= 0, CONSTRUCTION, NETWORK).astype(np.int64)
    for i, label in relabels.items():
        labels[int(i)] = CANONICAL_LABELS.index(label)
        sources[int(i)] = USER
    return labels, sources
