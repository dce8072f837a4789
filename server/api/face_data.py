"""Recorded face data for the semantic face model: consenting performers, capture sessions, frames.

Nothing is stored for a performer who has not agreed to the consent text (``consent: true``);
``DELETE /face-data/performers/{performerId}`` removes everything of theirs, rows and files.
Storage, limits and the file layout are in :mod:`server.face_data`; the training dataset is made
from it by ``python -m training.vae.dataset from-server``.

Writes follow the expressions API's order: the chunk file is written (atomically) first, the row
that names it commits next, and files no longer referenced are deleted after the commit.
"""

from __future__ import annotations

import sqlite3
from typing import Annotated

import numpy as np
from fastapi import APIRouter, HTTPException, Path, Response
from pydantic import BaseModel, ConfigDict, Field, StrictBool, StringConstraints
from pydantic.alias_generators import to_camel

from server import db as dbm
from server.api.deps import AppSettings, Db
from server.api.schemas import ErrorResponse
from server.face_data import (
    MAX_FRAMES_PER_UPLOAD,
    NEUTRAL,
    VERTEX_VALUES,
    FaceDataError,
    normalise_expression,
    parse_frames,
    remove_sessions,
    session_frames,
    write_chunk,
)
from server.storage import now_iso, remove_quietly


def operation_id(route) -> str:
    """``create_face_performer`` -> ``createFacePerformer``: the names a generated client exposes."""
    return to_camel(route.name)


_ERRORS = {
    404: {"model": ErrorResponse, "description": "An id in the path does not exist."},
    422: {"model": ErrorResponse, "description": "The request is invalid; detail names the problem."},
}
_CONSENT = {400: {"model": ErrorResponse, "description": "Consent was not given."}}
_TOO_LARGE = {413: {"model": ErrorResponse, "description": "Too many frames, or a body over the server's size limit."}}

router = APIRouter(prefix="/face-data", tags=["face data"], responses=_ERRORS, generate_unique_id_function=operation_id)

PerformerId = Annotated[int, Path(alias="performerId", description="Performer id.")]
SessionId = Annotated[int, Path(alias="sessionId", description="Capture session id.")]
Name = Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=64)]


class _Wire(BaseModel):
    model_config = ConfigDict(alias_generator=to_camel, populate_by_name=True, serialize_by_alias=True)


class _Input(_Wire):
    model_config = ConfigDict(extra="forbid")


class FacePerformerCreate(_Input):
    """A performer who agrees to have their face data stored."""

    name: Name = Field(description="How the performer is listed (any name they choose).")
    # Strict: "yes" or 1 are not an agreement; only JSON true is.
    consent: StrictBool | None = Field(None, description="Must be true: the performer agreed to consentText.")
    consent_text: Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=4000)] = Field(
        description="The exact consent wording the performer was shown and agreed to; stored with the time."
    )


class FaceSessionPublic(_Wire):
    """A capture session (one identity of the dataset) and what it holds."""

    id: int
    created_at: str
    frame_count: int
    expressions: dict[str, int] = Field(description="Frames per expression name.")


class FacePerformerPublic(_Wire):
    """A performer and their sessions."""

    id: int
    name: str
    consent_at: str
    sessions: list[FaceSessionPublic] = Field(default_factory=list)


class FaceFrame(_Input):
    """One captured frame."""

    vertices: list[float] = Field(
        description=f"{VERTEX_VALUES} numbers: the 468 canonical vertices (x, y, z each, cm) with rigid head "
        "motion removed (training.vae.capture.canonical_space_vertices)."
    )
    blendshapes: list[float] = Field(description="MediaPipe's 52 blendshape scores (0..1) in its output order.")


class FaceFramesUpload(_Input):
    """Frames of one expression for a session; 'neutral' frames are the session's identity."""

    expression: str = Field(description="Expression name: 1-64 letters, digits, spaces, '_', '-', '.'.")
    frames: list[FaceFrame] = Field(description=f"At most {MAX_FRAMES_PER_UPLOAD} frames per request.")


class FaceFramesResult(_Wire):
    """The session after an upload."""

    frame_count: int = Field(description="Frames the session now holds, all expressions.")
    added: int
    expressions: dict[str, int]


class FaceNeutral(_Wire):
    """The mean of a session's neutral frames: the performer's face for the identity encoder."""

    vertices: list[float] = Field(description=f"{VERTEX_VALUES} numbers, canonical space, cm.")
    frame_count: int = Field(description="Neutral frames averaged.")


# --- lookups --------------------------------------------------------------------------------------


def _performer_row(db: sqlite3.Connection, performer_id: int) -> sqlite3.Row:
    row = db.execute("SELECT * FROM face_performers WHERE id = ?", (performer_id,)).fetchone()
    if row is None:
        raise HTTPException(404, f"performer {performer_id} does not exist")
    return row


def _session_row(db: sqlite3.Connection, session_id: int) -> sqlite3.Row:
    row = db.execute("SELECT * FROM face_sessions WHERE id = ?", (session_id,)).fetchone()
    if row is None:
        raise HTTPException(404, f"capture session {session_id} does not exist")
    return row


def _expression_counts(db: sqlite3.Connection, session_id: int) -> dict[str, int]:
    rows = db.execute(
        "SELECT expression, sum(frame_count) AS n FROM face_chunks WHERE session_id = ?"
        " GROUP BY expression ORDER BY min(id)",
        (session_id,),
    )
    return {r["expression"]: r["n"] for r in rows}


def _session_public(db: sqlite3.Connection, row: sqlite3.Row) -> FaceSessionPublic:
    counts = _expression_counts(db, row["id"])
    return FaceSessionPublic(id=row["id"], created_at=row["created_at"], frame_count=sum(counts.values()),
                             expressions=counts)


def _performer_public(db: sqlite3.Connection, row: sqlite3.Row) -> FacePerformerPublic:
    sessions = db.execute("SELECT * FROM face_sessions WHERE performer_id = ? ORDER BY id", (row["id"],)).fetchall()
    return FacePerformerPublic(id=row["id"], name=row["name"], consent_at=row["consent_at"],
                               sessions=[_session_public(db, s) for s in sessions])


# --- performers -----------------------------------------------------------------------------------


@router.post("/performers", response_model=FacePerformerPublic, status_code=201, responses=_CONSENT)
def create_face_performer(body: FacePerformerCreate, db: Db) -> FacePerformerPublic:
    """Register a performer; refused (400) unless ``consent`` is true."""
    if body.consent is not True:
        raise HTTPException(
            400,
            "consent is required: the performer must agree to the consent text (send consent: true) "
            "before any face data is stored",
        )
    now = now_iso()
    with dbm.transaction(db):
        performer_id = db.execute(
            "INSERT INTO face_performers (name, consent_text, consent_at) VALUES (?, ?, ?)",
            (body.name, body.consent_text, now),
        ).lastrowid
    return _performer_public(db, _performer_row(db, performer_id))


@router.get("/performers", response_model=list[FacePerformerPublic])
def list_face_performers(db: Db) -> list[FacePerformerPublic]:
    """Every performer with their sessions and frame counts, oldest first."""
    rows = db.execute("SELECT * FROM face_performers ORDER BY id").fetchall()
    return [_performer_public(db, r) for r in rows]


@router.delete("/performers/{performerId}", status_code=204, response_class=Response, response_model=None)
def delete_face_performer(performer_id: PerformerId, db: Db, settings: AppSettings) -> Response:
    """Delete the performer and all their data: sessions, frames, files, and the consent record."""
    with dbm.transaction(db):
        _performer_row(db, performer_id)
        sessions = [r["id"] for r in db.execute("SELECT id FROM face_sessions WHERE performer_id = ?", (performer_id,))]
        db.execute("DELETE FROM face_performers WHERE id = ?", (performer_id,))  # cascades to sessions, chunks
    remove_sessions(settings.data_dir, sessions)
    return Response(status_code=204)


# --- sessions -------------------------------------------------------------------------------------


@router.post("/performers/{performerId}/sessions", response_model=FaceSessionPublic, status_code=201)
def create_face_session(performer_id: PerformerId, db: Db) -> FaceSessionPublic:
    """Start a capture session (one identity): record neutral first, then the guided expressions."""
    with dbm.transaction(db):
        _performer_row(db, performer_id)
        session_id = db.execute(
            "INSERT INTO face_sessions (performer_id, created_at) VALUES (?, ?)", (performer_id, now_iso())
        ).lastrowid
    return _session_public(db, _session_row(db, session_id))


@router.delete("/sessions/{sessionId}", status_code=204, response_class=Response, response_model=None)
def delete_face_session(session_id: SessionId, db: Db, settings: AppSettings) -> Response:
    """Delete a session with its frames and files."""
    with dbm.transaction(db):
        _session_row(db, session_id)
        db.execute("DELETE FROM face_sessions WHERE id = ?", (session_id,))
    remove_sessions(settings.data_dir, [session_id])
    return Response(status_code=204)


@router.post("/sessions/{sessionId}/frames", response_model=FaceFramesResult, responses=_TOO_LARGE)
def upload_face_frames(session_id: SessionId, body: FaceFramesUpload, db: Db, settings: AppSettings) -> FaceFramesResult:
    """Add frames of one expression to a session."""
    _session_row(db, session_id)
    if len(body.frames) > MAX_FRAMES_PER_UPLOAD:
        raise HTTPException(
            413, f"{len(body.frames)} frames in one request; send at most {MAX_FRAMES_PER_UPLOAD} per request"
        )
    try:
        expression = normalise_expression(body.expression)
        frames = parse_frames([(f.vertices, f.blendshapes) for f in body.frames])
    except FaceDataError as exc:
        raise HTTPException(422, str(exc)) from None
    rel = write_chunk(settings.data_dir, session_id, frames)
    try:
        with dbm.transaction(db):
            _session_row(db, session_id)  # may have been deleted while the file was written
            db.execute(
                "INSERT INTO face_chunks (session_id, expression, file, frame_count, sha256, created_at)"
                " VALUES (?, ?, ?, ?, ?, ?)",
                (session_id, expression, rel, frames.frame_count, frames.sha256(), now_iso()),
            )
    except BaseException:
        remove_quietly(settings.data_dir, rel)
        raise
    counts = _expression_counts(db, session_id)
    return FaceFramesResult(frame_count=sum(counts.values()), added=frames.frame_count, expressions=counts)


@router.get("/sessions/{sessionId}/neutral", response_model=FaceNeutral)
def get_face_session_neutral(session_id: SessionId, db: Db, settings: AppSettings) -> FaceNeutral:
    """The mean of the session's neutral frames (for "use my face": the identity encoder's input)."""
    _session_row(db, session_id)
    neutral = session_frames(db, settings.data_dir, session_id, NEUTRAL).get(NEUTRAL)
    if neutral is None:
        raise HTTPException(404, f"capture session {session_id} has no neutral frames: record neutral first")
    mean = neutral.vertices.astype(np.float64).mean(axis=0)
    return FaceNeutral(vertices=[float(x) for x in mean], frame_count=neutral.frame_count)
