"""The user's relabels of a character's expression database (docs/formats/retarget-pack.md), as the
server writes them and training reads them: ``<data folder>/characters/<character>/labels.json``.

Entries are named by index in the database a seed, count and plan version reproduce; a file made
for another database keeps its relabels but :func:`relabels_for` applies none of them.
"""

from __future__ import annotations

import json
import os
import re
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from common.data_folder import atomic_write

FORMAT = "mimic.character-labels"
VERSION = 1
LABELS_FILE = "labels.json"
#: The seven canonical expressions (recognition.canonical.labels.CANONICAL_LABELS; common/ imports nothing of recognition).
CANONICAL = ("neutral", "anger", "disgust", "fear", "joy", "sadness", "surprise")
CHARACTER_ID = re.compile(r"^[a-z][a-z0-9-]{0,39}$")
#: More relabels than any database has entries is a malformed file, not a user's work.
MAX_RELABELS = 100_000


class LabelsError(ValueError):
    """A labels file or request that cannot be used; the message says what is wrong and what to do."""


def default_data_dir() -> Path:
    return Path(os.environ.get("MIMIC_DATA_DIR", "data"))


def labels_path(data_dir: Path, character: str) -> Path:
    if not CHARACTER_ID.match(character):
        raise LabelsError(f"{character!r} is not a character id (lower-case letters, digits and dashes)")
    return Path(data_dir) / "characters" / character / LABELS_FILE


def validate(doc: Any, character: str) -> dict:
    """The document, checked; raises LabelsError naming the first problem."""
    if not isinstance(doc, dict):
        raise LabelsError("a labels document is a JSON object")
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise LabelsError(f"not a {FORMAT} version {VERSION} document (format {doc.get('format')!r}, version {doc.get('version')!r})")
    if doc.get("character") != character:
        raise LabelsError(f"the document is for {doc.get('character')!r}, not {character!r}")
    database = doc.get("database")
    if not isinstance(database, dict) or any(not isinstance(database.get(k), int) or isinstance(database.get(k), bool) for k in ("seed", "count", "planVersion")):
        raise LabelsError("database must name the seed, count and planVersion (whole numbers) of the database relabelled")
    relabels = doc.get("relabels")
    if not isinstance(relabels, dict):
        raise LabelsError("relabels must be an object of entry index → expression")
    if len(relabels) > MAX_RELABELS:
        raise LabelsError(f"{len(relabels)} relabels; at most {MAX_RELABELS}")
    for k, v in relabels.items():
        if not (isinstance(k, str) and k.isdigit() and int(k) < database["count"]):
            raise LabelsError(f"relabel key {k!r} is not an entry index below the database's count {database['count']}")
        if v not in CANONICAL:
            raise LabelsError(f"entry {k}: {v!r} is not one of {', '.join(CANONICAL)}")
    return doc


def read_labels(data_dir: Path, character: str) -> dict | None:
    """The stored document, or None when the user relabelled nothing; a damaged file raises LabelsError."""
    path = labels_path(data_dir, character)
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise LabelsError(f"{path}: unreadable ({e}); fix or delete it (it holds only relabels)") from e
    try:
        return validate(doc, character)
    except LabelsError as e:
        raise LabelsError(f"{path}: {e}") from e


def write_labels(data_dir: Path, character: str, database: dict, relabels: dict[int, str]) -> dict:
    """Store the relabels (replacing the file whole, atomically) and return the document written."""
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "character": character,
        "database": {k: database[k] for k in ("seed", "count", "planVersion")},
        "relabels": {str(int(k)): v for k, v in sorted(relabels.items(), key=lambda kv: int(kv[0]))},
        "updatedAt": datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }
    validate(doc, character)
    atomic_write(labels_path(data_dir, character), json.dumps(doc, indent=1).encode())
    return doc


def relabels_for(doc: dict | None, seed: int, count: int, plan_version: int) -> dict[int, str]:
    """The relabels that apply to the database of this seed, count and plan version (entry → label)."""
    if not doc:
        return {}
    d = doc["database"]
    if (d["seed"], d["count"], d["planVersion"]) != (seed, count, plan_version):
        return {}
    return {int(k): v for k, v in doc["relabels"].items()}
