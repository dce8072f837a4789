"""Recorded face data for the semantic face model: consenting performers, capture sessions, frames.

Nothing is stored for a performer who has not agreed to the consent text (``consent: true``);
deleting a performer (``/face-data/performers/{performerId}``) removes everything of theirs, rows and files.
The format and its checks are in :mod:`common.face_data`, the files in :mod:`server.face_data`, the
rows in :mod:`server.queries.face_data`; the training dataset is made from them by
``python -m training.vae.dataset from-server``.

Writes follow the expressions API's order: the chunk file is written (atomically) first, the row
that names it commits next, and files no longer referenced are deleted after the commit.
"""

from __future__ import annotations

import sqlite3
from typing import Annotated

import numpy as np
from fastapi import APIRouter, HTTPException, Path, Response
from pydantic import Field, StrictBool, StringConstraints

from common.face_data import NEUTRAL, VERTEX_VALUES, FaceDataError, normalise_expression, parse_frames, session_frames
from server import db as dbm
from server.api.common import ERRORS, ID_RANGE, ErrorResponse, Input, Name, Wire, found, operation_id
from server.api.deps import AppSettings, Db
from server.queries import face_data as rows
from server.face_data import MAX_FRAMES_PER_UPLOAD, remove_sessions, write_chunk
from server.storage import remove_quietly

_CONSENT = {400: {"model": ErrorResponse, "description": "Consent was not given."}}
_TOO_LARGE = {413: {"model": ErrorResponse, "description": "Too many frames, or a body over the server's size limit."}}

router = APIRouter(prefix="/face-data", tags=["face data"], responses=ERRORS, generate_unique_id_function=operation_id)

PerformerId = Annotated[int, Path(alias="performerId", description="Performer id.", **ID_RANGE)]
SessionId = Annotated[int, Path(alias="sessionId", description="Capture session id.", **ID_RANGE)]

class FacePerformerCreate(Input):
    """A performer who agrees to have their face data stored."""

    name: Name = Field(description="How the performer is listed (any name they choose).")
    # Strict: "yes" or 1 are not an agreement; only JSON true is.
    consent: StrictBool | None = Field(None, description="Must be true: the performer agreed to consentText.")
    consent_text: Annotated[str, StringConstraints(strip_whitespace=True, min_length=1, max_length=4000)] = Field(
        description="The exact consent wording the performer was shown and agreed to; stored with the time."
    )


class FaceSessionPublic(Wire):
    """A capture session (one identity of the dataset) and what it holds."""

    id: int
    created_at: str
    frame_count: int
    expressions: dict[str, int] = Field(description="Frames per expression name.")


class FacePerformerPublic(Wire):
    """A performer and their sessions."""

    id: int
    name: str
    consent_at: str
    sessions: list[FaceSessionPublic] = Field(default_factory=list)


class FaceFrame(Input):
    """One captured frame."""

    vertices: list[float] = Field(
        description=f"{VERTEX_VALUES} numbers: the 468 canonical vertices (x, y, z each, cm) with rigid head "
        "motion removed (training.vae.capture.canonical_space_vertices)."
    )
    blendshapes: list[float] = Field(description="MediaPipe's 52 blendshape scores (0..1) in its output order.")


class FaceFramesUpload(Input):
    """Frames of one expression for a session; 'neutral' frames are the session's identity."""

    expression: str = Field(description="Expression name: 1-64 letters, digits, spaces, '_', '-', '.'.")
    frames: list[FaceFrame] = Field(description=f"At most {MAX_FRAMES_PER_UPLOAD} frames per request.")


class FaceFramesResult(Wire):
    """The session after an upload."""

    frame_count: int = Field(description="Frames the session now holds, all expressions.")
    added: int
    expressions: dict[str, int]


class FaceNeutral(Wire):
    """The mean of a session's neutral frames: the performer's face for the identity encoder."""

    vertices: list[float] = Field(description=f"{VERTEX_VALUES} numbers, canonical space, cm.")
    frame_count: int = Field(description="Neutral frames averaged.")


# --- lookups --------------------------------------------------------------------------------------


def _performer_row(db: sqlite3.Connection, performer_id: int) -> sqlite3.Row:
    return found(rows.performer(db, performer_id), "performer", performer_id)


def _session_row(db: sqlite3.Connection, session_id: int) -> sqlite3.Row:
    return found(rows.session(db, session_id), "capture session", session_id)


def _session_public(db: sqlite3.Connection, row: sqlite3.Row) -> FaceSessionPublic:
    counts = rows.expression_counts(db, row["id"])
    return FaceSessionPublic(id=row["id"], created_at=row["created_at"], frame_count=sum(counts.values()),
                             expressions=counts)


def _performer_public(db: sqlite3.Connection, row: sqlite3.Row) -> FacePerformerPublic:
    return FacePerformerPublic(id=row["id"], name=row["name"], consent_at=row["consent_at"],
                               sessions=[_session_public(db, s) for s in rows.sessions_of(db, row["id"])])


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
    with dbm.transaction(db):
        performer_id = rows.insert_performer(db, body.name, body.consent_text)
    return _performer_public(db, _performer_row(db, performer_id))


@router.get("/performers", response_model=list[FacePerformerPublic])
def list_face_performers(db: Db) -> list[FacePerformerPublic]:
    """Every performer with their sessions and frame counts, oldest first."""
    return [_performer_public(db, r) for r in rows.performers(db)]


@router.delete("/performers/{performerId}", status_code=204, response_class=Response, response_model=None)
def delete_face_performer(performer_id: PerformerId, db: Db, settings: AppSettings) -> Response:
    """Delete the performer and all their data: sessions, frames, files, and the consent record."""
    with dbm.transaction(db):
        _performer_row(db, performer_id)
        sessions = [r["id"] for r in rows.sessions_of(db, performer_id)]
        rows.delete_performer(db, performer_id)
    remove_sessions(settings.data_dir, sessions)
    return Response(status_code=204)


# --- sessions -------------------------------------------------------------------------------------


@router.post("/performers/{performerId}/sessions", response_model=FaceSessionPublic, status_code=201)
def create_face_session(performer_id: PerformerId, db: Db) -> FaceSessionPublic:
    """Start a capture session (one identity): record neutral first, then the guided expressions."""
    with dbm.transaction(db):
        _performer_row(db, performer_id)
        session_id = rows.insert_session(db, performer_id)
    return _session_public(db, _session_row(db, session_id))


@router.delete("/sessions/{sessionId}", status_code=204, response_class=Response, response_model=None)
def delete_face_session(session_id: SessionId, db: Db, settings: AppSettings) -> Response:
    """Delete a session with its frames and files."""
    with dbm.transaction(db):
        _session_row(db, session_id)
        rows.delete_session(db, session_id)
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
            rows.insert_chunk(db, session_id, expression, rel, frames.frame_count, frames.sha256())
    except BaseException:
        remove_quietly(settings.data_dir, rel)
        raise
    counts = rows.expression_counts(db, session_id)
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
