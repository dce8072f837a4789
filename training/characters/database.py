"""Reading a character's expression database (`npm run characters:db`; the layout is described in
scripts/lib/characterDatabase.mjs).

    db = load_database(Path(".cache/characters/pip"))
    db.controls, db.labels, db.eq5, db.crops()

Anything missing or malformed raises ``DatabaseError`` saying which file and what to do: a
half-written or stale database must never train a network quietly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from recognition.canonical.labels import CANONICAL_LABELS

FORMAT = "mimic.character-database"
VERSION = 1
ROOT = Path(__file__).resolve().parents[2]
DATABASE_DIR = ROOT / ".cache" / "characters"


class DatabaseError(ValueError):
    pass


def database_names(root: Path) -> list[str]:
    """The characters with a database in `root` (not the hidden folders a run writes into first)."""
    root = Path(root)
    if not root.is_dir():
        return []
    return sorted(d.name for d in root.iterdir() if not d.name.startswith(".") and (d / "database.json").is_file())


@dataclass
class CharacterDatabase:
    character: str
    directory: Path
    manifest: dict
    kinds: list[str]
    #: Canonical expression of each entry, or None (a random combination not labelled yet).
    labels: list[str | None]
    #: "construction" for key poses; None while unlabelled.
    label_sources: list[str | None]
    #: (N, controls) in the rig's control order.
    controls: np.ndarray
    #: (N, 10) eq. 5 measurements (features/geometry.ts EQ5_NAMES); NaN where the eyes were degenerate.
    eq5: np.ndarray
    neutral_eq5: np.ndarray
    crop_files: list[Path] = field(repr=False)

    def __len__(self) -> int:
        return len(self.labels)

    def crops(self, indices=None) -> np.ndarray:
        """(N, 112, 112, 3) uint8 RGB face crops (all entries, or those at `indices`)."""
        from PIL import Image

        files = self.crop_files if indices is None else [self.crop_files[i] for i in indices]
        size = self.manifest["crop"]["size"]
        out = np.empty((len(files), size, size, 3), np.uint8)
        for k, f in enumerate(files):
            try:
                with Image.open(f) as im:
                    a = np.asarray(im.convert("RGB"))
            except (OSError, ValueError) as e:
                raise DatabaseError(f"{f}: not a readable PNG ({e}); make the database again: npm run characters:db -- --character {self.character} --force") from e
            if a.shape != (size, size, 3):
                raise DatabaseError(f"{f}: crop is {a.shape[1]}x{a.shape[0]}, the database says {size}x{size}")
            out[k] = a
        return out

    def label_indices(self) -> np.ndarray:
        """Each entry's label as an index of CANONICAL_LABELS, -1 where unlabelled."""
        return np.array([-1 if x is None else CANONICAL_LABELS.index(x) for x in self.labels], np.int64)


def load_database(directory: Path) -> CharacterDatabase:
    directory = Path(directory)
    manifest_path = directory / "database.json"
    again = f"make it with: npm run characters:db -- --character {directory.name}"
    if not manifest_path.is_file():
        raise DatabaseError(f"{directory} holds no expression database (no database.json); {again}")
    try:
        manifest = json.loads(manifest_path.read_text())
    except (OSError, json.JSONDecodeError) as e:
        raise DatabaseError(f"{manifest_path}: not JSON ({e}); {again} --force") from e
    if manifest.get("format") != FORMAT:
        raise DatabaseError(f"{manifest_path}: format is {manifest.get('format')!r}, not {FORMAT!r}")
    if manifest.get("version") != VERSION:
        raise DatabaseError(f"{manifest_path}: version {manifest.get('version')}, this code reads version {VERSION}; {again} --force")
    if manifest.get("complete") is not True:
        raise DatabaseError(f"{manifest_path}: the database is incomplete; {again} --force")
    entries_path = directory / manifest["entries"]
    try:
        entries = [json.loads(line) for line in entries_path.read_text().splitlines() if line.strip()]
    except (OSError, json.JSONDecodeError) as e:
        raise DatabaseError(f"{entries_path}: unreadable ({e}); {again} --force") from e
    if len(entries) != manifest["count"]:
        raise DatabaseError(f"{entries_path}: {len(entries)} entries, database.json says {manifest['count']}; {again} --force")
    n_controls = len(manifest["controlNames"])
    for i, e in enumerate(entries):
        if e.get("index") != i or len(e.get("controls", [])) != n_controls:
            raise DatabaseError(f"{entries_path} line {i + 1}: expected entry {i} with {n_controls} controls")
        if e.get("label") is not None and e["label"] not in CANONICAL_LABELS:
            raise DatabaseError(f"{entries_path} line {i + 1}: label {e['label']!r} is not a canonical expression")
    nan = [float("nan")] * len(manifest["eq5Names"])
    return CharacterDatabase(
        character=manifest["character"],
        directory=directory,
        manifest=manifest,
        kinds=[e["kind"] for e in entries],
        labels=[e["label"] for e in entries],
        label_sources=[e["labelSource"] for e in entries],
        controls=np.array([e["controls"] for e in entries], np.float32),
        eq5=np.array([e["eq5"] if e["eq5"] is not None else nan for e in entries], np.float64),
        neutral_eq5=np.array(manifest["neutral"]["eq5"], np.float64),
        crop_files=[directory / e["crop"] for e in entries],
    )
