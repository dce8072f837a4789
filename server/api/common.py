"""What every router shares: the wire base classes, the error body, operation ids, path parameters
used by more than one router, the 404 every lookup by id raises, and the types that bound numbers
and names (the limits themselves are in server/take_format/limits.py).

Routers import from here (and from ``server.queries`` for rows), never from one another.
"""

from __future__ import annotations

import re
import sqlite3
from typing import Annotated, Any, TypeVar

from fastapi import HTTPException, Path
from pydantic import AfterValidator, BaseModel, ConfigDict, StringConstraints
from pydantic.alias_generators import to_camel
from pydantic_core import PydanticCustomError

from server.queries import recordings, sets
from server.storage import training_data_hash
from server.take_format.limits import MAX_DB_ID, name_character_problem

T = TypeVar("T")


def _plain_name(name: str) -> str:
    problem = name_character_problem(name)
    if problem is not None:
        raise PydanticCustomError("name_character", "{problem}", {"problem": problem})
    return name


# A name a user gives (a set, an expression, a performer): 1-64 characters after trimming, none of
# them a control or bidirectional control character (limits.name_character_problem says which).
Name = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=64), AfterValidator(_plain_name)]
# Ids in paths and queries: SQLite's INTEGER range (limits.MAX_DB_ID), so a huge one is a 422, not a 500.
ID_RANGE = {"ge": 1, "le": MAX_DB_ID}
SetId = Annotated[int, Path(alias="setId", description="Expression set id.", **ID_RANGE)]


class Wire(BaseModel):
    """A JSON body: camelCase on the wire, snake_case in Python (accepted in bodies too)."""

    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, serialize_by_alias=True)


class Input(Wire):
    """A request body: unknown fields are refused, so a typo never passes silently."""

    model_config = ConfigDict(extra="forbid")


class ErrorResponse(Wire):
    """Every 4xx/5xx body: ``detail`` says what is wrong in words; ``errors`` lists each field problem."""

    detail: str
    errors: list[dict[str, Any]] | None = None


ERRORS = {
    404: {"model": ErrorResponse, "description": "An id in the path does not exist."},
    422: {"model": ErrorResponse, "description": "The request is invalid; detail names the problem."},
}
TOO_LARGE = {413: {"model": ErrorResponse, "description": "The body is over the server's size limit."}}


def operation_id(route) -> str:
    """``create_expression_set`` -> ``createExpressionSet``: the names a generated client exposes."""
    return to_camel(route.name)


def found(row: T | None, what: str, row_id: int) -> T:
    """``row``, or a 404 that names the kind of thing and its id."""
    if row is None:
        raise HTTPException(404, f"{what} {row_id} does not exist")
    return row


def set_or_404(db: sqlite3.Connection, set_id: int) -> sqlite3.Row:
    """The expression set's row, or a 404 naming the id."""
    return found(sets.get(db, set_id), "expression set", set_id)


def set_training_hash(db: sqlite3.Connection, row: sqlite3.Row) -> str:
    """The training-data hash a model trained on the set now would carry."""
    pairs = [(r["label"], r["sha256"]) for r in recordings.training_inputs(db, row["id"])]
    return training_data_hash(row["feature_schema_version"], sets.blocks(row), pairs)


def download_name(name: str, fallback: str, suffix: str) -> str:
    """A file name for Content-Disposition: ``name`` cut to safe characters, then ``suffix``."""
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.") or fallback
    return f"{stem}{suffix}"
