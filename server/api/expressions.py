"""Expression sets, their expressions and recordings, and export / import of a whole set.

Ids are global integers, so leaf resources have short paths (``/expressions/{expressionId}``,
``/recordings/{recordingId}``) and collections hang under their parent.

Writes follow one order everywhere: new files are written (atomically) first, the transaction that
references them commits next, and files no longer referenced are deleted last. A failure at any
point therefore leaves the acknowledged state intact; at worst an unreferenced file stays behind,
which the next start sweeps away.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path as FsPath
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path, Query, Request, Response
from fastapi.concurrency import run_in_threadpool

from common.data_folder import atomic_write, dumps, new_file_name
from recognition.features.schema import BLOCK_NAMES, FEATURE_SCHEMA_VERSION, HANDCRAFTED_BLOCK_NAMES, block_size
from server import db as dbm
from server.api.common import (
    ERRORS,
    ID_RANGE,
    TOO_LARGE,
    ErrorResponse,
    Name,
    SetId,
    download_name,
    found,
    operation_id,
    set_or_404,
    set_training_hash,
)
from server.api.deps import AppSettings, Db, Jobs
from server.api.schemas import (
    EXPORT_FORMAT,
    EXPORT_VERSION,
    NEUTRAL,
    ExpressionCreate,
    ExpressionPublic,
    ExpressionSetCreate,
    ExpressionSetExport,
    ExpressionSetPublic,
    ExpressionSetSummary,
    ExpressionSetUpdate,
    ExpressionUpdate,
    RecordingData,
    RecordingPublic,
)
from server.queries import expressions, jobs as job_rows, models, recordings, sets
from server.queries.recordings import StoredFile
from server.db import now_iso
from server.recordings import UploadError, parse_recording, recording_to_wire
from server.storage import RECORDINGS_DIR, RecordingArrays, code_version, encode_recording, load_recording, remove_quietly
from server.training import write_model_files
from server.api.errors import DISK_FULL
from server.set_import import MAX_PART_BYTES, read_set_export
from server.uploads import spool_body

_CONFLICT = {409: {"model": ErrorResponse, "description": "Conflicts with what is stored (e.g. a duplicate name)."}}

router = APIRouter(tags=["expressions"], responses=ERRORS, generate_unique_id_function=operation_id)

ExpressionId = Annotated[int, Path(alias="expressionId", description="Expression id.", **ID_RANGE)]
RecordingId = Annotated[int, Path(alias="recordingId", description="Recording id.", **ID_RANGE)]


# --- lookups --------------------------------------------------------------------------------------


def _expression_row(db: sqlite3.Connection, expression_id: int) -> sqlite3.Row:
    return found(expressions.get(db, expression_id), "expression", expression_id)


def _recording_row(db: sqlite3.Connection, recording_id: int) -> sqlite3.Row:
    return found(recordings.get(db, recording_id), "recording", recording_id)


def _expression_public(r: sqlite3.Row) -> ExpressionPublic:
    return ExpressionPublic(
        id=r["id"],
        set_id=r["set_id"],
        name=r["name"],
        is_neutral=bool(r["is_neutral"]),
        recording_count=r["recording_count"],
        frame_count=r["frame_count"],
        created_at=r["created_at"],
    )


def _summary(row: sqlite3.Row) -> dict[str, Any]:
    return {
        "id": row["id"],
        "name": row["name"],
        "feature_blocks": sets.blocks(row),
        "feature_schema_version": row["feature_schema_version"],
        "current_model_id": row["current_model_id"],
        "created_at": row["created_at"],
        "updated_at": row["updated_at"],
    }


def _set_public(db: sqlite3.Connection, set_id: int) -> ExpressionSetPublic:
    row = set_or_404(db, set_id)
    digest = set_training_hash(db, row)
    up_to_date = None
    if row["current_model_id"] is not None:
        model = models.get(db, row["current_model_id"])
        up_to_date = model is not None and model["training_data_hash"] == digest
    return ExpressionSetPublic(
        **_summary(row),
        feature_count=sum(block_size(b) for b in sets.blocks(row)),
        expressions=[_expression_public(r) for r in expressions.counted_of_set(db, set_id)],
        training_data_hash=digest,
        model_up_to_date=up_to_date,
    )


def _recording_public(row: sqlite3.Row) -> RecordingPublic:
    return RecordingPublic(
        id=row["id"],
        expression_id=row["expression_id"],
        set_id=row["set_id"],
        frame_count=row["frame_count"],
        duration_ms=row["duration_ms"],
        has_landmarks=bool(row["has_landmarks"]),
        has_crops=bool(row["has_crops"]),
        sha256=row["sha256"],
        size_bytes=row["size_bytes"],
        created_at=row["created_at"],
        updated_at=row["updated_at"],
    )


def _duplicate_name(set_id: int, name: str) -> HTTPException:
    return HTTPException(409, f"expression set {set_id} already has an expression named {name!r} (names ignore case)")


def _check_not_neutral_name(name: str) -> None:
    if name.casefold() == NEUTRAL:
        raise HTTPException(409, f"{name!r} is the neutral expression every set already has; choose another name")


# --- sets -----------------------------------------------------------------------------------------


@router.get("/sets", response_model=list[ExpressionSetSummary])
def list_expression_sets(db: Db) -> list[ExpressionSetSummary]:
    """All expression sets, oldest first."""
    return [ExpressionSetSummary(**_summary(r)) for r in sets.all_sets(db)]


@router.post("/sets", response_model=ExpressionSetPublic, status_code=201)
def create_expression_set(body: ExpressionSetCreate, db: Db) -> ExpressionSetPublic:
    """Create a set; it starts with its neutral expression."""
    # The default stays what it was before `cnn` existed: a set that asks for none never needs the network.
    chosen = set(body.feature_blocks if body.feature_blocks is not None else HANDCRAFTED_BLOCK_NAMES)
    if not chosen:
        raise HTTPException(422, "featureBlocks is empty: a set needs at least one feature block")
    blocks = [b for b in BLOCK_NAMES if b in chosen]  # schema order, so vectors concatenate the same way everywhere
    now = now_iso()
    with dbm.transaction(db):
        set_id = sets.insert(db, body.name, blocks, FEATURE_SCHEMA_VERSION, now)
        expressions.insert(db, set_id, NEUTRAL, now, is_neutral=True)
    return _set_public(db, set_id)


@router.get("/sets/{setId}", response_model=ExpressionSetPublic)
def get_expression_set(set_id: SetId, db: Db) -> ExpressionSetPublic:
    """One set with its expressions and model state."""
    return _set_public(db, set_id)


@router.patch("/sets/{setId}", response_model=ExpressionSetPublic)
def update_expression_set(set_id: SetId, body: ExpressionSetUpdate, db: Db) -> ExpressionSetPublic:
    """Rename a set."""
    with dbm.transaction(db):
        set_or_404(db, set_id)
        sets.rename(db, set_id, body.name)
    return _set_public(db, set_id)


@router.delete("/sets/{setId}", status_code=204, response_class=Response, response_model=None)
def delete_expression_set(set_id: SetId, db: Db, settings: AppSettings, jobs: Jobs) -> Response:
    """Delete a set with its expressions, recordings, models and jobs; stops its running training."""
    with dbm.transaction(db):
        set_or_404(db, set_id)
        files = [r["file"] for r in recordings.training_inputs(db, set_id)]
        for m in models.of_set(db, set_id):
            files += [m["file"], m["meta_file"]]
        job_ids = job_rows.ids_of_set(db, set_id)
        sets.delete(db, set_id)
    jobs.stop_jobs(job_ids)
    remove_quietly(settings.data_dir, *files)
    return Response(status_code=204)


# --- expressions ----------------------------------------------------------------------------------


@router.get("/sets/{setId}/expressions", response_model=list[ExpressionPublic])
def list_expressions(set_id: SetId, db: Db) -> list[ExpressionPublic]:
    """The set's expressions, neutral first, then in the order they were added."""
    set_or_404(db, set_id)
    return [_expression_public(r) for r in expressions.counted_of_set(db, set_id)]


@router.post("/sets/{setId}/expressions", response_model=ExpressionPublic, status_code=201, responses=_CONFLICT)
def create_expression(set_id: SetId, body: ExpressionCreate, db: Db) -> ExpressionPublic:
    """Add an expression to a set by name."""
    _check_not_neutral_name(body.name)
    try:
        with dbm.transaction(db):
            set_or_404(db, set_id)
            expression_id = expressions.insert(db, set_id, body.name, now_iso())
            sets.touch(db, set_id)
    except sqlite3.IntegrityError:
        raise _duplicate_name(set_id, body.name) from None
    return _expression_public(expressions.counted(db, expression_id))


@router.get("/expressions/{expressionId}", response_model=ExpressionPublic)
def get_expression(expression_id: ExpressionId, db: Db) -> ExpressionPublic:
    """One expression with its recording and frame counts."""
    return _expression_public(found(expressions.counted(db, expression_id), "expression", expression_id))


@router.patch("/expressions/{expressionId}", response_model=ExpressionPublic, responses=_CONFLICT)
def update_expression(expression_id: ExpressionId, body: ExpressionUpdate, db: Db) -> ExpressionPublic:
    """Rename an expression; the set's model is then out of date until trained again."""
    try:
        with dbm.transaction(db):
            row = _expression_row(db, expression_id)
            if row["is_neutral"]:
                raise HTTPException(409, "the neutral expression cannot be renamed; the recogniser relies on it")
            _check_not_neutral_name(body.name)
            expressions.rename(db, expression_id, body.name)
            sets.touch(db, row["set_id"])
    except sqlite3.IntegrityError:
        raise _duplicate_name(row["set_id"], body.name) from None
    return _expression_public(expressions.counted(db, expression_id))


@router.delete(
    "/expressions/{expressionId}", status_code=204, response_class=Response, response_model=None, responses=_CONFLICT
)
def delete_expression(expression_id: ExpressionId, db: Db, settings: AppSettings) -> Response:
    """Delete an expression and its recordings (not the neutral one)."""
    with dbm.transaction(db):
        row = _expression_row(db, expression_id)
        if row["is_neutral"]:
            raise HTTPException(409, "the neutral expression cannot be deleted; every set has one")
        files = [r["file"] for r in recordings.of_expression(db, expression_id)]
        expressions.delete(db, expression_id)
        sets.touch(db, row["set_id"])
    remove_quietly(settings.data_dir, *files)
    return Response(status_code=204)


# --- recordings -----------------------------------------------------------------------------------


def _parse_or_422(data: RecordingData, blocks: list[str], where: str = "recording") -> RecordingArrays:
    try:
        return parse_recording(data, blocks, where)
    except UploadError as exc:
        raise HTTPException(422, str(exc)) from None


def _write_recording(data_dir: FsPath, rec: RecordingArrays) -> StoredFile:
    raw = encode_recording(rec)
    rel = new_file_name(RECORDINGS_DIR, ".npz")
    atomic_write(data_dir / rel, raw)
    duration = float(rec.timestamps_ms[-1] - rec.timestamps_ms[0])
    return StoredFile(rel, rec.frame_count, rec.landmarks is not None, rec.crops is not None, duration, rec.sha256(), len(raw))


@router.get("/expressions/{expressionId}/recordings", response_model=list[RecordingPublic])
def list_recordings(expression_id: ExpressionId, db: Db) -> list[RecordingPublic]:
    """The expression's recordings, oldest first."""
    row = _expression_row(db, expression_id)
    rows = recordings.of_expression(db, expression_id)
    return [_recording_public({**dict(r), "set_id": row["set_id"]}) for r in rows]  # type: ignore[arg-type]


@router.post(
    "/expressions/{expressionId}/recordings", response_model=RecordingPublic, status_code=201, responses=TOO_LARGE
)
def create_recording(expression_id: ExpressionId, body: RecordingData, db: Db, settings: AppSettings) -> RecordingPublic:
    """Upload a recording of an expression: per-frame features (the set's blocks), optional landmarks and crops."""
    expression = _expression_row(db, expression_id)
    rec = _parse_or_422(body, sets.blocks(set_or_404(db, expression["set_id"])))
    stored = _write_recording(settings.data_dir, rec)
    now = now_iso()
    try:
        with dbm.transaction(db):
            _expression_row(db, expression_id)  # may have been deleted while the file was written
            recording_id = recordings.insert(db, expression_id, stored, now)
            sets.touch(db, expression["set_id"], now)
    except BaseException:
        remove_quietly(settings.data_dir, stored.file)
        raise
    return _recording_public(_recording_row(db, recording_id))


@router.get("/recordings/{recordingId}", response_model=RecordingPublic)
def get_recording(recording_id: RecordingId, db: Db) -> RecordingPublic:
    """A recording's metadata."""
    return _recording_public(_recording_row(db, recording_id))


@router.get("/recordings/{recordingId}/frames", response_model=RecordingData)
def get_recording_frames(recording_id: RecordingId, db: Db, settings: AppSettings) -> Response:
    """The recording's frames in the upload's form (to show the captured frames, or re-train elsewhere)."""
    row = _recording_row(db, recording_id)
    rec = load_recording(settings.data_dir / row["file"])
    # Serialised directly: running megabytes of floats through the response model adds nothing.
    return Response(dumps(recording_to_wire(rec)), media_type="application/json")


@router.put("/recordings/{recordingId}", response_model=RecordingPublic, responses=TOO_LARGE)
def replace_recording(recording_id: RecordingId, body: RecordingData, db: Db, settings: AppSettings) -> RecordingPublic:
    """Retake: replace a recording's frames, keeping its id; the old frames stay until the new ones are stored."""
    row = _recording_row(db, recording_id)
    rec = _parse_or_422(body, sets.blocks(set_or_404(db, row["set_id"])))
    stored = _write_recording(settings.data_dir, rec)
    try:
        with dbm.transaction(db):
            old = _recording_row(db, recording_id)
            recordings.replace(db, recording_id, stored, now_iso())
            sets.touch(db, old["set_id"])
    except BaseException:
        remove_quietly(settings.data_dir, stored.file)
        raise
    remove_quietly(settings.data_dir, old["file"])
    return _recording_public(_recording_row(db, recording_id))


@router.delete("/recordings/{recordingId}", status_code=204, response_class=Response, response_model=None)
def delete_recording(recording_id: RecordingId, db: Db, settings: AppSettings) -> Response:
    """Delete a recording."""
    with dbm.transaction(db):
        row = _recording_row(db, recording_id)
        recordings.delete(db, recording_id)
        sets.touch(db, row["set_id"])
    remove_quietly(settings.data_dir, row["file"])
    return Response(status_code=204)


# --- export / import ------------------------------------------------------------------------------


@router.get("/sets/{setId}/export", response_model=ExpressionSetExport)
def export_expression_set(set_id: SetId, db: Db, settings: AppSettings) -> Response:
    """The whole set as one JSON file: expressions, every recording's frames, and the current model."""
    row = set_or_404(db, set_id)
    blocks = sets.blocks(row)
    exported = []
    for e in expressions.of_set(db, set_id):
        files = [r["file"] for r in recordings.of_expression(db, e["id"])]
        wire = [recording_to_wire(load_recording(settings.data_dir / f)) for f in files]
        exported.append({"name": e["name"], "isNeutral": bool(e["is_neutral"]), "recordings": wire})
    model = None
    if row["current_model_id"] is not None:
        m = models.get(db, row["current_model_id"])
        model = {
            "document": json.loads((settings.data_dir / m["file"]).read_bytes()),
            "metadata": json.loads((settings.data_dir / m["meta_file"]).read_bytes()),
        }
    document = {
        "format": EXPORT_FORMAT,
        "version": EXPORT_VERSION,
        "exportedAt": now_iso(),
        "codeVersion": code_version(),
        "set": {"name": row["name"], "featureBlocks": blocks, "featureSchemaVersion": row["feature_schema_version"]},
        "expressions": exported,
        "model": model,
    }
    filename = download_name(row["name"], "expression-set", ".mimic-set.json")
    return Response(
        dumps(document),
        media_type="application/json",
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


def _corrupt(message: str) -> HTTPException:
    return HTTPException(422, f"import file is not a valid Mimic expression-set export: {message}")


_SET_FILE_BODY = {
    "requestBody": {
        "required": True,
        "description": "An expression-set export file, as GET /sets/{setId}/export writes it.",
        "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ExpressionSetExport"}}},
    }
}


@router.post(
    "/sets/import",
    response_model=ExpressionSetPublic,
    status_code=201,
    responses={**TOO_LARGE, **DISK_FULL},
    openapi_extra=_SET_FILE_BODY,
)
async def import_expression_set(
    request: Request,
    db: Db,
    settings: AppSettings,
    name: Annotated[Name | None, Query(description="Name for the new set (the same rules as any set name).")] = None,
) -> ExpressionSetPublic:
    """Create a new set (new ids) from an export file; all of it is stored, or nothing is.

    The file is spooled to the data folder's disk and read one recording at a time in a worker
    thread (server/set_import.py), so memory stays a few recordings' worth and the server answers meanwhile.
    """
    spool, size = await spool_body(request, settings)

    def store() -> ExpressionSetPublic:
        imported = read_set_export(
            spool,
            size,
            write_recording=lambda rec: _write_recording(settings.data_dir, rec),
            remove=lambda files: remove_quietly(settings.data_dir, *files),
            max_recording_bytes=max(settings.max_upload_bytes, MAX_PART_BYTES),
        )
        written = list(imported.files)
        try:
            model_files = None
            if imported.model_bytes is not None:
                model_files = write_model_files(settings.data_dir, imported.model_bytes, imported.model_metadata)
                written += list(model_files)
            now = now_iso()
            with dbm.transaction(db):
                set_id = sets.insert(db, name or imported.name, imported.blocks, FEATURE_SCHEMA_VERSION, now)
                for e in imported.expressions:
                    expression_id = expressions.insert(db, set_id, e.name, now, is_neutral=e.is_neutral)
                    for item in e.files:
                        recordings.insert(db, expression_id, item, now)
                if model_files is not None:
                    models.insert(db, set_id, model_files, len(imported.model_bytes), imported.model_metadata, None)
        except BaseException:
            remove_quietly(settings.data_dir, *written)
            raise
        return _set_public(db, set_id)

    with spool:
        return await run_in_threadpool(store)


__all__ = ["router"]
