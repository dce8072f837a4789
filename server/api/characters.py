"""A character's expression database as the user reviews it: their relabels of its entries
(``<data folder>/characters/<character>/labels.json``, docs/formats/retarget-pack.md).

The review grid (web/src/ui/characterReview) reads the pack the page serves, applies these
relabels over the pack's labels and saves the user's corrections here; the next
``python -m training.characters.ship`` trains with them. Only a character whose pack the page
serves has a database to relabel. A stored file that cannot be read is reported and left as it is:
neither a read nor a save replaces it.
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Path
from pydantic import Field

from common.character_labels import CANONICAL, CHARACTER_ID, FORMAT, VERSION, LabelsError
from server.api.common import ERRORS, ErrorResponse, Input, Wire, operation_id
from server.api.deps import AppSettings
from server.character_labels import PACKS_DIR, DamagedLabelsFile, has_pack, read_stored, store

_ERRORS = {
    **ERRORS,
    404: {"model": ErrorResponse, "description": "The page serves no retarget pack for that character."},
    409: {"model": ErrorResponse, "description": "The stored labels file is damaged; it is left as it is."},
}
router = APIRouter(prefix="/characters", tags=["characters"], responses=_ERRORS, generate_unique_id_function=operation_id)

CharacterId = Annotated[
    str, Path(pattern=CHARACTER_ID.pattern, description="The character's id (pip, grumbold, fennick): lower-case letters, digits and dashes.")
]
CanonicalLabel = Literal[CANONICAL]  # type: ignore[valid-type]


class CharacterDatabaseRef(Input):
    """The database the relabels name: its entries are reproducible from these three numbers."""

    seed: int = Field(ge=0, le=0xFFFFFFFF)
    count: int = Field(ge=1, le=1_000_000)
    plan_version: int = Field(ge=1)


class CharacterLabelsUpdate(Input):
    """Every relabel of the character (the stored file is replaced whole)."""

    database: CharacterDatabaseRef = Field(description="The pack's database block (seed, count, planVersion).")
    # Keys are checked by common.character_labels.validate, whose words name the count to stay below.
    relabels: dict[str, CanonicalLabel] = Field(description="Entry index (a decimal string, below count) → expression.")


class CharacterLabelsDocument(Wire):
    """The stored relabels; database null and relabels {} while the user has relabelled nothing."""

    # No defaults: every field is always sent, so the generated client's type has none optional.
    format: Literal[FORMAT]  # type: ignore[valid-type]
    version: Literal[VERSION]  # type: ignore[valid-type]
    character: str
    database: CharacterDatabaseRef | None
    relabels: dict[str, CanonicalLabel]
    updated_at: str | None = Field(description="When the relabels were saved (UTC, ISO 8601); null before the first save.")


def _pack_or_404(settings, character: str) -> None:
    if not has_pack(settings.web_dist, character):
        raise HTTPException(
            404,
            f"no retarget pack for {character!r} in {settings.web_dist / PACKS_DIR}: make it with "
            "python -m training.characters.ship, then npm run setup copies it there",
        )


def _public(character: str, doc: dict | None) -> CharacterLabelsDocument:
    if not doc:
        return CharacterLabelsDocument(format=FORMAT, version=VERSION, character=character, database=None, relabels={}, updated_at=None)
    # Only the fields of the format: a hand-edited file's extra keys are not an error here.
    database = CharacterDatabaseRef(**{k: doc["database"][k] for k in ("seed", "count", "planVersion")})
    return CharacterLabelsDocument(format=FORMAT, version=VERSION, character=character, database=database,
                                   relabels=doc["relabels"], updated_at=doc.get("updatedAt"))


def _damaged(character: str, e: DamagedLabelsFile) -> HTTPException:
    return HTTPException(409, f"{character}: {e}")


@router.get("/{character}/labels", response_model=CharacterLabelsDocument)
def get_character_labels(character: CharacterId, settings: AppSettings) -> CharacterLabelsDocument:
    """The user's relabels of the character's database (an empty document when there are none)."""
    _pack_or_404(settings, character)
    try:
        doc = read_stored(settings.data_dir, character)
    except DamagedLabelsFile as e:
        raise _damaged(character, e) from None
    return _public(character, doc)


@router.put("/{character}/labels", response_model=CharacterLabelsDocument)
def put_character_labels(character: CharacterId, body: CharacterLabelsUpdate, settings: AppSettings) -> CharacterLabelsDocument:
    """Store the relabels (replacing the file whole, atomically: a failed save keeps the previous file)."""
    _pack_or_404(settings, character)
    database = body.database.model_dump(by_alias=True)
    relabels = {int(k): v for k, v in body.relabels.items()}
    try:
        doc = store(settings.data_dir, character, database, relabels)
    except DamagedLabelsFile as e:
        raise _damaged(character, e) from None
    except LabelsError as e:
        raise HTTPException(422, f"relabels not saved: {e}; send entry indices of the pack's database only") from None
    return _public(character, doc)
