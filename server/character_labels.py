"""The user's relabels of a character's expression database, as files: which characters have a pack
the page serves, and reading and writing ``<data folder>/characters/<character>/labels.json``.

The document, its checks and the atomic write are :mod:`common.character_labels` (training reads
the same file); this module adds what only the server knows: where the served packs are.
"""

from __future__ import annotations

from pathlib import Path

from common.character_labels import CHARACTER_ID, LabelsError, read_labels, write_labels

__all__ = ["DamagedLabelsFile", "LabelsError", "PACKS_DIR", "has_pack", "read_stored", "store"]

#: Where, inside the built web app, setup's copy of models/characters/ is served.
PACKS_DIR = Path("models") / "characters"


class DamagedLabelsFile(Exception):
    """The stored file cannot be read; the message names it and says to fix or delete it."""


def has_pack(web_dist: Path, character: str) -> bool:
    """True when the page serves ``<character>.pack.json``: only such a character's database can be reviewed."""
    return bool(CHARACTER_ID.match(character)) and (web_dist / PACKS_DIR / f"{character}.pack.json").is_file()


def read_stored(data_dir: Path, character: str) -> dict | None:
    """The stored document, or None when nothing was relabelled; a damaged file raises DamagedLabelsFile (and stays)."""
    try:
        return read_labels(data_dir, character)
    except LabelsError as e:
        advice = "" if "delete" in str(e) else "; fix or delete it (it holds only relabels)"
        raise DamagedLabelsFile(f"the stored relabels cannot be read: {e}{advice}") from e


def store(data_dir: Path, character: str, database: dict, relabels: dict[int, str]) -> dict:
    """Replace the stored relabels, atomically; a damaged file is refused rather than replaced, so
    relabels it may still hold are not lost without the user deciding."""
    read_stored(data_dir, character)
    return write_labels(data_dir, character, database, relabels)
