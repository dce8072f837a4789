"""Training jobs (start, status, progress stream) and the trained models they produce.

Progress reaches the browser two ways, both read from the job row the supervisor updates:
``GET /jobs/{jobId}`` to poll, and ``GET /jobs/{jobId}/events``, a Server-Sent Events stream that
sends the job (as JSON ``data``) whenever it changes and ends after its final state. A browser's
``EventSource`` reconnects when a stream ends, so the client closes it on 'succeeded' or 'failed'.
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import AsyncIterable
from contextlib import closing
from typing import Annotated

import anyio
from fastapi import APIRouter, Depends, HTTPException, Path, Query, Response
from fastapi.sse import EventSourceResponse

from server import db as dbm
from server.api.common import ERRORS, ID_RANGE, ErrorResponse, SetId, found, operation_id, set_or_404, set_training_hash
from server.api.deps import AppSettings, Db, Jobs
from server.api.schemas import (
    NEUTRAL,
    ExpressionModelDocument,
    ModelMetadata,
    ModelPublic,
    TrainingJobCreate,
    TrainingJobPublic,
)
from server.queries import expressions, jobs as job_rows, models, recordings, sets
from server.training import QueueFull, active_jobs_of_set

router = APIRouter(responses=ERRORS, generate_unique_id_function=operation_id)

ModelId = Annotated[int, Path(alias="modelId", description="Trained model id.", **ID_RANGE)]
JobId = Annotated[int, Path(alias="jobId", description="Training job id.", **ID_RANGE)]
EVENT_POLL_S = 0.2  # how often the event stream looks for a change; the bar needs no finer steps
FINAL = ("succeeded", "failed")


# --- models ---------------------------------------------------------------------------------------


def _model_public(row: sqlite3.Row, current_id: int | None, data_dir) -> ModelPublic:
    metadata = json.loads((data_dir / row["meta_file"]).read_bytes())
    return ModelPublic(
        id=row["id"],
        set_id=row["set_id"],
        version=row["version"],
        is_current=row["id"] == current_id,
        job_id=row["job_id"],
        size_bytes=row["size_bytes"],
        metadata=ModelMetadata.model_validate(metadata),
    )


def _model_row(db: sqlite3.Connection, model_id: int) -> sqlite3.Row:
    return found(models.get(db, model_id), "model", model_id)


@router.get("/sets/{setId}/models", response_model=list[ModelPublic], tags=["models"])
def list_models(set_id: SetId, db: Db, settings: AppSettings) -> list[ModelPublic]:
    """Every model trained for the set, newest first; ``isCurrent`` marks the one in use."""
    current = set_or_404(db, set_id)["current_model_id"]
    return [_model_public(r, current, settings.data_dir) for r in models.of_set(db, set_id)]


@router.get("/models/{modelId}", response_model=ModelPublic, tags=["models"])
def get_model(model_id: ModelId, db: Db, settings: AppSettings) -> ModelPublic:
    """A model's metadata sidecar: labels, feature schema, training-data hash, code version."""
    row = _model_row(db, model_id)
    return _model_public(row, row["current_model_id"], settings.data_dir)


@router.get(
    "/models/{modelId}/document",
    tags=["models"],
    response_model=ExpressionModelDocument,
)
def get_model_document(model_id: ModelId, db: Db, settings: AppSettings) -> Response:
    """The model JSON as recognition.classify.model writes it (what the browser's recogniser loads)."""
    row = _model_row(db, model_id)
    # Sent as stored: the file is immutable, so its sha256 in the metadata stays valid for the bytes.
    return Response((settings.data_dir / row["file"]).read_bytes(), media_type="application/json")


# --- jobs -----------------------------------------------------------------------------------------


def _job_public(row: sqlite3.Row) -> TrainingJobPublic:
    return TrainingJobPublic(
        id=row["id"],
        set_id=row["set_id"],
        status=row["status"],
        progress=row["progress"],
        stage=row["stage"],
        error=row["error"],
        model_id=row["model_id"],
        worker_pid=row["worker_pid"],
        training_data_hash=row["training_data_hash"],
        created_at=row["created_at"],
        started_at=row["started_at"],
        finished_at=row["finished_at"],
    )


def _job_row(db: sqlite3.Connection, job_id: int) -> sqlite3.Row:
    return found(job_rows.get(db, job_id), "training job", job_id)


def _trainable(db: sqlite3.Connection, set_id: int, min_frames: int) -> None:
    """422 unless the set has neutral plus at least one expression, each with enough frames."""
    counted = expressions.counted_of_set(db, set_id)
    if len(counted) < 2:
        raise HTTPException(
            422,
            f"expression set {set_id} has fewer than two expressions (only {counted[0]['name']!r}); add at least "
            "one expression besides neutral before training",
        )
    short = [f"{e['name']!r} has {e['frame_count']}" for e in counted if e["frame_count"] < min_frames]
    if short:
        raise HTTPException(
            422,
            f"too few frames to train expression set {set_id}: {', '.join(short)}; every expression, neutral "
            f"included, needs at least {min_frames} recorded frames (min_frames_per_expression)",
        )


@router.post(
    "/sets/{setId}/jobs",
    response_model=TrainingJobPublic,
    status_code=202,
    tags=["training"],
    responses={
        409: {"model": ErrorResponse, "description": "The set already has a job queued or running."},
        429: {
            "model": ErrorResponse,
            "description": "The training queue is full (max_queued_jobs); retry after the Retry-After seconds.",
            "headers": {"Retry-After": {"description": "Seconds to wait before retrying.", "schema": {"type": "integer"}}},
        },
        503: {"model": ErrorResponse, "description": "The server is shutting down."},
    },
)
def create_training_job(
    set_id: SetId, db: Db, settings: AppSettings, jobs: Jobs, body: TrainingJobCreate | None = None
) -> TrainingJobPublic:
    """Start training the set's recordings in a worker process; follow it at /jobs/{jobId}(/events).

    One job per set at a time (409 while one is queued or running), and at most max_queued_jobs
    waiting for a free worker (429 with Retry-After beyond that).
    """
    options = body or TrainingJobCreate()
    job_id, reserved = None, False
    try:
        with dbm.transaction(db):
            row = set_or_404(db, set_id)
            busy = [r for r in active_jobs_of_set(db, set_id) if jobs.is_tracked(r["id"])]
            if busy:
                raise HTTPException(
                    409,
                    f"expression set {set_id} is already training (job {busy[0]['id']} is {busy[0]['status']}); "
                    f"wait for it to finish (GET /api/jobs/{busy[0]['id']}) before starting another",
                )
            _trainable(db, set_id, settings.min_frames_per_expression)
            blocks = sets.blocks(row)
            # What the worker trains on is fixed here, in the same transaction as the checks.
            config = {
                "setId": set_id,
                "seed": options.seed,
                "blocks": blocks,
                "featureSchemaVersion": row["feature_schema_version"],
                "featureSchema": f"v{row['feature_schema_version']}:{'+'.join(blocks)}",
                "neutralLabel": NEUTRAL,
                "trainingDataHash": set_training_hash(db, row),
                "recordings": [
                    {"id": r["id"], "label": r["label"], "file": r["file"], "sha256": r["sha256"]}
                    for r in recordings.training_inputs(db, set_id)
                ],
            }
            # Under the write lock: requests at once take places one after the other.
            try:
                jobs.reserve(settings.max_queued_jobs)
            except QueueFull as exc:
                raise HTTPException(429, str(exc), headers={"Retry-After": str(exc.retry_after_s)}) from None
            except RuntimeError as exc:
                raise HTTPException(503, f"training could not start: {exc}") from None
            reserved = True
            job_id = job_rows.insert_queued(db, set_id, config["trainingDataHash"], config)
            jobs.track(job_id)
    except BaseException:
        if reserved:  # the job was not created after all (or its commit failed): give its place back
            jobs.release(job_id)
        raise
    try:
        jobs.submit(job_id, reserved=True)
    except RuntimeError as exc:
        with dbm.transaction(db):
            job_rows.mark_failed(db, job_id, f"could not start: {exc}")
        raise HTTPException(503, f"training job {job_id} could not start: {exc}") from None
    return _job_public(_job_row(db, job_id))


@router.get("/jobs", response_model=list[TrainingJobPublic], tags=["training"])
def list_training_jobs(
    db: Db, set_id: Annotated[int | None, Query(alias="setId", description="Only this set's jobs.", **ID_RANGE)] = None
) -> list[TrainingJobPublic]:
    """Training jobs, newest first."""
    if set_id is not None:
        set_or_404(db, set_id)
    return [_job_public(r) for r in job_rows.newest_first(db, set_id)]


@router.get("/jobs/{jobId}", response_model=TrainingJobPublic, tags=["training"])
def get_training_job(job_id: JobId, db: Db) -> TrainingJobPublic:
    """A job's status, progress (0-1) and stage."""
    return _job_public(_job_row(db, job_id))


def _existing_job(job_id: JobId, db: Db) -> int:
    # A dependency, so an unknown id is a plain 404 before the event stream starts.
    _job_row(db, job_id)
    return job_id


@router.get(
    "/jobs/{jobId}/events",
    response_class=EventSourceResponse,
    tags=["training"],
    # Spelled out: with a `model`, FastAPI would list these errors under text/event-stream.
    responses={
        status: {"description": desc, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorResponse"}}}}
        for status, desc in ((404, "The job does not exist."), (422, "The job id is not an integer."))
    },
)
async def stream_training_job_events(
    job_id: Annotated[int, Depends(_existing_job)], settings: AppSettings
) -> AsyncIterable[TrainingJobPublic]:
    """Server-Sent Events: the job as JSON each time it changes; the stream ends after its final state."""
    last = None
    with closing(dbm.connect(settings.db_path)) as conn:
        while True:
            row = job_rows.get(conn, job_id)
            if row is None:  # its set was deleted
                return
            job = _job_public(row)
            key = (job.status, job.progress, job.stage)
            if key != last:
                last = key
                yield job
            # A closed connection cancels this generator at the sleep, so no disconnect check is needed.
            if job.status in FINAL:
                return
            await anyio.sleep(EVENT_POLL_S)


__all__ = ["router"]
