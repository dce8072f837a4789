"""Expression sets, their expressions and recordings, and export / import of a whole set.

Ids are global integers, so leaf resources have short paths (``/expressions/{expressionId}``,
``/recordings/{recordingId}``) and collections hang under their parent.

Writes follow one order everywhere: new files are written (atomically) first, the transaction that
references them commits next, and files no longer referenced are deleted last. A failure at any
point therefore leaves the acknowledged state intact; at worst an unreferenced file stays behind,
which the next start sweeps away.
"""

from __future__ import annotations

import hashlib
import json
import re
import sqlite3
from pathlib import Path as FsPath
from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path, Query, Response
from pydantic.alias_generators import to_camel

from recognition.classify.model import ModelFormatError, model_from_json
from recognition.features.schema import BLOCK_NAMES, FEATURE_SCHEMA_VERSION, HANDCRAFTED_BLOCK_NAMES, block_size
from server import db as dbm
from server.api.deps import AppSettings, Db, Jobs
from server.api.schemas import (
    EXPORT_FORMAT,
    EXPORT_VERSION,
    NEUTRAL,
    ErrorResponse,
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
from server.recordings import UploadError, parse_recording, recording_to_wire
from server.storage import (
    RECORDINGS_DIR,
    RecordingArrays,
    atomic_write,
    code_version,
    dumps,
    encode_recording,
    load_recording,
    new_file_name,
    now_iso,
    remove_quietly,
    training_data_hash,
)
from server.training import insert_model, write_model_files


def operation_id(route) -> str:
    """``create_expression_set`` -> ``createExpressionSet``: the names a generated client exposes."""
    return to_camel(route.name)


_ERRORS = {
    404: {"model": ErrorResponse, "description": "An id in the path does not exist."},
    422: {"model": ErrorResponse, "description": "The request is invalid; detail names the problem."},
}
_CONFLICT = {409: {"model": ErrorResponse, "description": "Conflicts with what is stored (e.g. a duplicate name)."}}
_TOO_LARGE = {413: {"model": ErrorResponse, "description": "The body is over the server's size limit."}}

router = APIRouter(tags=["expressions"], responses=_ERRORS, generate_unique_id_function=operation_id)

SetId = Annotated[int, Path(alias="setId", description="Expression set id.")]
ExpressionId = Annotated[int, Path(alias="expressionId", description="Expression id.")]
RecordingId = Annotated[int, Path(alias="recordingId", description="Recording id.")]


# --- lookups --------------------------------------------------------------------------------------


def row_or_404(db: sqlite3.Connection, sql: str, row_id: int, what: str) -> sqlite3.Row:
    """The one row `sql` selects for `row_id`, or a 404 that names the kind of thing and its id."""
    row = db.execute(sql, (row_id,)).fetchone()
    if row is None:
        raise HTTPException(404, f"{what} {row_id} does not exist")
    return row


def get_set_row(db: sqlite3.Connection, set_id: int) -> sqlite3.Row:
    """The set's row, or a 404 naming the id."""
    return row_or_404(db, "SELECT * FROM expression_sets WHERE id = ?", set_id, "expression set")


def _expression_row(db: sqlite3.Connection, expression_id: int) -> sqlite3.Row:
    return row_or_404(db, "SELECT * FROM expressions WHERE id = ?", expression_id, "expression")


def _recording_row(db: sqlite3.Connection, recording_id: int) -> sqlite3.Row:
    return row_or_404(
        db,
        "SELECT r.*, e.set_id FROM recordings r JOIN expressions e ON e.id = r.expression_id WHERE r.id = ?",
        recording_id,
        "recording",
    )


def set_blocks(row: sqlite3.Row) -> list[str]:
    """The set's feature block names, in schema order."""
    return json.loads(row["feature_blocks"])


def current_training_inputs(db: sqlite3.Connection, set_id: int) -> list[sqlite3.Row]:
    """Every recording of the set with its expression's name (label), in a stable order."""
    return db.execute(
        "SELECT r.id, r.file, r.sha256, r.frame_count, e.name AS label FROM recordings r"
        " JOIN expressions e ON e.id = r.expression_id WHERE e.set_id = ? ORDER BY e.id, r.id",
        (set_id,),
    ).fetchall()


def set_training_hash(db: sqlite3.Connection, row: sqlite3.Row) -> str:
    """The training-data hash a model trained on the set now would carry."""
    pairs = [(r["label"], r["sha256"]) for r in current_training_inputs(db, row["id"])]
    return training_data_hash(row["feature_schema_version"], set_blocks(row), pairs)


def _expressions(db: sqlite3.Connection, where: str, params: tuple) -> list[ExpressionPublic]:
    rows = db.execute(
        "SELECT e.*, count(r.id) AS recording_count, coalesce(sum(r.frame_count), 0) AS frame_count"
        f" FROM expressions e LEFT JOIN recordings r ON r.expression_id = e.id WHERE {where}"
        " GROUP BY e.id ORDER BY e.is_neutral DESC, e.id",
        params,
    ).fetchall()
    return [
        ExpressionPublic(
            id=r["id"],
            set_id=r["set_id"],
            name=r["name"],
            is_neutral=bool(r["is_neutral"]),
            recording_count=r["recording_count"],
            frame_count=r["frame_count"],
            created_at=r["created_at"],
        )
        for r in rows
    ]


def _summary(row: sqlite3.Row) -> dict[str, Any]:
    return {
        "id": row["id"],
        "name": row["name"],
        "feature_blocks": set_blocks(row),
        "feature_schema_version": row["feature_schema_version"],
        "current_model_id": row["current_model_id"],
        "created_at": row["created_at"],
        "updated_at": row["updated_at"],
    }


def _set_public(db: sqlite3.Connection, set_id: int) -> ExpressionSetPublic:
    row = get_set_row(db, set_id)
    digest = set_training_hash(db, row)
    up_to_date = None
    if row["current_model_id"] is not None:
        model = db.execute("SELECT training_data_hash FROM models WHERE id = ?", (row["current_model_id"],)).fetchone()
        up_to_date = model is not None and model["training_data_hash"] == digest
    return ExpressionSetPublic(
        **_summary(row),
        feature_count=sum(block_size(b) for b in set_blocks(row)),
        expressions=_expressions(db, "e.set_id = ?", (set_id,)),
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
    rows = db.execute("SELECT * FROM expression_sets ORDER BY id").fetchall()
    return [ExpressionSetSummary(**_summary(r)) for r in rows]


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
        set_id = db.execute(
            "INSERT INTO expression_sets (name, feature_blocks, feature_schema_version, created_at, updated_at)"
            " VALUES (?, ?, ?, ?, ?)",
            (body.name, json.dumps(blocks), FEATURE_SCHEMA_VERSION, now, now),
        ).lastrowid
        db.execute(
            "INSERT INTO expressions (set_id, name, is_neutral, created_at) VALUES (?, ?, 1, ?)", (set_id, NEUTRAL, now)
        )
    return _set_public(db, set_id)


@router.get("/sets/{setId}", response_model=ExpressionSetPublic)
def get_expression_set(set_id: SetId, db: Db) -> ExpressionSetPublic:
    """One set with its expressions and model state."""
    return _set_public(db, set_id)


@router.patch("/sets/{setId}", response_model=ExpressionSetPublic)
def update_expression_set(set_id: SetId, body: ExpressionSetUpdate, db: Db) -> ExpressionSetPublic:
    """Rename a set."""
    with dbm.transaction(db):
        get_set_row(db, set_id)
        db.execute("UPDATE expression_sets SET name = ?, updated_at = ? WHERE id = ?", (body.name, now_iso(), set_id))
    return _set_public(db, set_id)


@router.delete("/sets/{setId}", status_code=204, response_class=Response, response_model=None)
def delete_expression_set(set_id: SetId, db: Db, settings: AppSettings, jobs: Jobs) -> Response:
    """Delete a set with its expressions, recordings, models and jobs; stops its running training."""
    with dbm.transaction(db):
        get_set_row(db, set_id)
        files = [r["file"] for r in current_training_inputs(db, set_id)]
        for m in db.execute("SELECT file, meta_file FROM models WHERE set_id = ?", (set_id,)):
            files += [m["file"], m["meta_file"]]
        job_ids = [r["id"] for r in db.execute("SELECT id FROM training_jobs WHERE set_id = ?", (set_id,))]
        db.execute("DELETE FROM expression_sets WHERE id = ?", (set_id,))
    jobs.stop_jobs(job_ids)
    remove_quietly(settings.data_dir, *files)
    return Response(status_code=204)


# --- expressions ----------------------------------------------------------------------------------


@router.get("/sets/{setId}/expressions", response_model=list[ExpressionPublic])
def list_expressions(set_id: SetId, db: Db) -> list[ExpressionPublic]:
    """The set's expressions, neutral first, then in the order they were added."""
    get_set_row(db, set_id)
    return _expressions(db, "e.set_id = ?", (set_id,))


@router.post("/sets/{setId}/expressions", response_model=ExpressionPublic, status_code=201, responses=_CONFLICT)
def create_expression(set_id: SetId, body: ExpressionCreate, db: Db) -> ExpressionPublic:
    """Add an expression to a set by name."""
    _check_not_neutral_name(body.name)
    try:
        with dbm.transaction(db):
            get_set_row(db, set_id)
            expression_id = db.execute(
                "INSERT INTO expressions (set_id, name, created_at) VALUES (?, ?, ?)", (set_id, body.name, now_iso())
            ).lastrowid
            db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now_iso(), set_id))
    except sqlite3.IntegrityError:
        raise _duplicate_name(set_id, body.name) from None
    return _expressions(db, "e.id = ?", (expression_id,))[0]


@router.get("/expressions/{expressionId}", response_model=ExpressionPublic)
def get_expression(expression_id: ExpressionId, db: Db) -> ExpressionPublic:
    """One expression with its recording and frame counts."""
    _expression_row(db, expression_id)
    return _expressions(db, "e.id = ?", (expression_id,))[0]


@router.patch("/expressions/{expressionId}", response_model=ExpressionPublic, responses=_CONFLICT)
def update_expression(expression_id: ExpressionId, body: ExpressionUpdate, db: Db) -> ExpressionPublic:
    """Rename an expression; the set's model is then out of date until trained again."""
    try:
        with dbm.transaction(db):
            row = _expression_row(db, expression_id)
            if row["is_neutral"]:
                raise HTTPException(409, "the neutral expression cannot be renamed; the recogniser relies on it")
            _check_not_neutral_name(body.name)
            db.execute("UPDATE expressions SET name = ? WHERE id = ?", (body.name, expression_id))
            db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now_iso(), row["set_id"]))
    except sqlite3.IntegrityError:
        raise _duplicate_name(row["set_id"], body.name) from None
    return _expressions(db, "e.id = ?", (expression_id,))[0]


@router.delete(
    "/expressions/{expressionId}", status_code=204, response_class=Response, response_model=None, responses=_CONFLICT
)
def delete_expression(expression_id: ExpressionId, db: Db, settings: AppSettings) -> Response:
    """Delete an expression and its recordings (not the neutral one)."""
    with dbm.transaction(db):
        row = _expression_row(db, expression_id)
        if row["is_neutral"]:
            raise HTTPException(409, "the neutral expression cannot be deleted; every set has one")
        files = [r["file"] for r in db.execute("SELECT file FROM recordings WHERE expression_id = ?", (expression_id,))]
        db.execute("DELETE FROM expressions WHERE id = ?", (expression_id,))
        db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now_iso(), row["set_id"]))
    remove_quietly(settings.data_dir, *files)
    return Response(status_code=204)


# --- recordings -----------------------------------------------------------------------------------


def _parse_or_422(data: RecordingData, blocks: list[str], where: str = "recording") -> RecordingArrays:
    try:
        return parse_recording(data, blocks, where)
    except UploadError as exc:
        raise HTTPException(422, str(exc)) from None


def _write_recording(data_dir: FsPath, rec: RecordingArrays) -> tuple[str, int, str]:
    raw = encode_recording(rec)
    rel = new_file_name(RECORDINGS_DIR, ".npz")
    atomic_write(data_dir / rel, raw)
    return rel, len(raw), rec.sha256()


def _recording_columns(rec: RecordingArrays) -> tuple:
    duration = float(rec.timestamps_ms[-1] - rec.timestamps_ms[0])
    return rec.frame_count, int(rec.landmarks is not None), int(rec.crops is not None), duration


@router.get("/expressions/{expressionId}/recordings", response_model=list[RecordingPublic])
def list_recordings(expression_id: ExpressionId, db: Db) -> list[RecordingPublic]:
    """The expression's recordings, oldest first."""
    row = _expression_row(db, expression_id)
    rows = db.execute("SELECT * FROM recordings WHERE expression_id = ? ORDER BY id", (expression_id,)).fetchall()
    return [_recording_public({**dict(r), "set_id": row["set_id"]}) for r in rows]  # type: ignore[arg-type]


@router.post(
    "/expressions/{expressionId}/recordings", response_model=RecordingPublic, status_code=201, responses=_TOO_LARGE
)
def create_recording(expression_id: ExpressionId, body: RecordingData, db: Db, settings: AppSettings) -> RecordingPublic:
    """Upload a recording of an expression: per-frame features (the set's blocks), optional landmarks and crops."""
    expression = _expression_row(db, expression_id)
    rec = _parse_or_422(body, set_blocks(get_set_row(db, expression["set_id"])))
    rel, size, digest = _write_recording(settings.data_dir, rec)
    now = now_iso()
    try:
        with dbm.transaction(db):
            _expression_row(db, expression_id)  # may have been deleted while the file was written
            recording_id = db.execute(
                "INSERT INTO recordings (expression_id, file, frame_count, has_landmarks, has_crops, duration_ms,"
                " sha256, size_bytes, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (expression_id, rel, *_recording_columns(rec), digest, size, now, now),
            ).lastrowid
            db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now, expression["set_id"]))
    except BaseException:
        remove_quietly(settings.data_dir, rel)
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


@router.put("/recordings/{recordingId}", response_model=RecordingPublic, responses=_TOO_LARGE)
def replace_recording(recording_id: RecordingId, body: RecordingData, db: Db, settings: AppSettings) -> RecordingPublic:
    """Retake: replace a recording's frames, keeping its id; the old frames stay until the new ones are stored."""
    row = _recording_row(db, recording_id)
    rec = _parse_or_422(body, set_blocks(get_set_row(db, row["set_id"])))
    rel, size, digest = _write_recording(settings.data_dir, rec)
    try:
        with dbm.transaction(db):
            old = _recording_row(db, recording_id)
            db.execute(
                "UPDATE recordings SET file = ?, frame_count = ?, has_landmarks = ?, has_crops = ?, duration_ms = ?,"
                " sha256 = ?, size_bytes = ?, updated_at = ? WHERE id = ?",
                (rel, *_recording_columns(rec), digest, size, now_iso(), recording_id),
            )
            db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now_iso(), old["set_id"]))
    except BaseException:
        remove_quietly(settings.data_dir, rel)
        raise
    remove_quietly(settings.data_dir, old["file"])
    return _recording_public(_recording_row(db, recording_id))


@router.delete("/recordings/{recordingId}", status_code=204, response_class=Response, response_model=None)
def delete_recording(recording_id: RecordingId, db: Db, settings: AppSettings) -> Response:
    """Delete a recording."""
    with dbm.transaction(db):
        row = _recording_row(db, recording_id)
        db.execute("DELETE FROM recordings WHERE id = ?", (recording_id,))
        db.execute("UPDATE expression_sets SET updated_at = ? WHERE id = ?", (now_iso(), row["set_id"]))
    remove_quietly(settings.data_dir, row["file"])
    return Response(status_code=204)


# --- export / import ------------------------------------------------------------------------------


def _download_name(name: str) -> str:
    stem = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.") or "expression-set"
    return f"{stem}.mimic-set.json"


@router.get("/sets/{setId}/export", response_model=ExpressionSetExport)
def export_expression_set(set_id: SetId, db: Db, settings: AppSettings) -> Response:
    """The whole set as one JSON file: expressions, every recording's frames, and the current model."""
    row = get_set_row(db, set_id)
    blocks = set_blocks(row)
    expressions = []
    for e in db.execute("SELECT * FROM expressions WHERE set_id = ? ORDER BY is_neutral DESC, id", (set_id,)).fetchall():
        files = [r["file"] for r in db.execute("SELECT file FROM recordings WHERE expression_id = ? ORDER BY id", (e["id"],))]
        recordings = [recording_to_wire(load_recording(settings.data_dir / f)) for f in files]
        expressions.append({"name": e["name"], "isNeutral": bool(e["is_neutral"]), "recordings": recordings})
    model = None
    if row["current_model_id"] is not None:
        m = db.execute("SELECT file, meta_file FROM models WHERE id = ?", (row["current_model_id"],)).fetchone()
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
        "expressions": expressions,
        "model": model,
    }
    return Response(
        dumps(document),
        media_type="application/json",
        headers={"Content-Disposition": f'attachment; filename="{_download_name(row["name"])}"'},
    )


def _corrupt(message: str) -> HTTPException:
    return HTTPException(422, f"import file is not a valid Mimic expression-set export: {message}")


@router.post("/sets/import", response_model=ExpressionSetPublic, status_code=201, responses=_TOO_LARGE)
def import_expression_set(
    body: ExpressionSetExport,
    db: Db,
    settings: AppSettings,
    name: Annotated[str | None, Query(min_length=1, max_length=64, description="Name for the new set.")] = None,
) -> ExpressionSetPublic:
    """Create a new set (new ids) from an export file; all of it is stored, or nothing is."""
    if body.set.feature_schema_version != FEATURE_SCHEMA_VERSION:
        raise _corrupt(
            f"its features follow feature schema {body.set.feature_schema_version}, this server uses "
            f"{FEATURE_SCHEMA_VERSION}; it cannot be trained here"
        )
    chosen = set(body.set.feature_blocks)
    blocks = [b for b in BLOCK_NAMES if b in chosen]
    if not blocks:
        raise _corrupt("set.featureBlocks is empty")
    names = [e.name.casefold() for e in body.expressions]
    if len(set(names)) != len(names):
        raise _corrupt("two expressions have the same name")
    neutrals = [e for e in body.expressions if e.is_neutral]
    if len(neutrals) != 1 or neutrals[0].name != NEUTRAL or NEUTRAL not in names:
        raise _corrupt(f"it must hold exactly one neutral expression, named {NEUTRAL!r}")

    parsed = []
    try:
        for i, e in enumerate(body.expressions):
            recs = [parse_recording(r, blocks, f"expressions[{i}] ({e.name!r}) recordings[{j}]") for j, r in enumerate(e.recordings)]
            parsed.append((e, recs))
    except UploadError as exc:
        raise _corrupt(str(exc)) from None

    model_bytes = metadata = None
    if body.model is not None:
        document = body.model.document.model_dump(mode="json")
        try:
            model = model_from_json(document)
        except ModelFormatError as exc:
            raise _corrupt(f"model: {exc}") from None
        if set(model.labels) - {e.name for e in body.expressions} or model.labels[0] != NEUTRAL:
            raise _corrupt(f"model labels {list(model.labels)} do not match the file's expressions")
        if model.n_features != sum(block_size(b) for b in blocks):
            raise _corrupt(f"model expects {model.n_features} features, the set's blocks give {sum(block_size(b) for b in blocks)}")
        model_bytes = dumps(document)
        metadata = {**body.model.metadata.model_dump(mode="json", by_alias=True), "modelSha256": hashlib.sha256(model_bytes).hexdigest()}

    written: list[str] = []
    try:
        stored = []
        for e, recs in parsed:
            items = []
            for r in recs:
                rel, size, sha = _write_recording(settings.data_dir, r)
                written.append(rel)
                items.append((r, rel, size, sha))
            stored.append((e, items))
        model_files = None
        if model_bytes is not None:
            model_files = write_model_files(settings.data_dir, model_bytes, metadata)
            written += list(model_files)
        now = now_iso()
        with dbm.transaction(db):
            set_id = db.execute(
                "INSERT INTO expression_sets (name, feature_blocks, feature_schema_version, created_at, updated_at)"
                " VALUES (?, ?, ?, ?, ?)",
                (name or body.set.name, json.dumps(blocks), FEATURE_SCHEMA_VERSION, now, now),
            ).lastrowid
            for e, items in stored:
                expression_id = db.execute(
                    "INSERT INTO expressions (set_id, name, is_neutral, created_at) VALUES (?, ?, ?, ?)",
                    (set_id, e.name, int(e.is_neutral), now),
                ).lastrowid
                for r, rel, size, sha in items:
                    db.execute(
                        "INSERT INTO recordings (expression_id, file, frame_count, has_landmarks, has_crops, duration_ms,"
                        " sha256, size_bytes, created_at, updated_at) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        (expression_id, rel, *_recording_columns(r), sha, size, now, now),
                    )
            if model_files is not None:
                insert_model(db, set_id, model_files, len(model_bytes), metadata, None)
    except BaseException:
        remove_quietly(settings.data_dir, *written)
        raise
    return _set_public(db, set_id)


__all__ = ["router", "get_set_row", "set_blocks", "current_training_inputs", "set_training_hash", "operation_id"]
