"""Training jobs: each runs in its own spawned worker process; the server only supervises and stores.

Why a process per job rather than a ``ProcessPoolExecutor``: a pool whose worker dies (killed, out
of memory) is broken for every other job; here a dead worker fails only its own job. A thread pool
of ``training_workers`` supervisor threads bounds how many run at once; the rest wait as 'queued'.

The worker gets file paths and hashes, loads the recordings itself, calls the training function
the app was created with (``create_app(settings, training_function=...)``; tests pass their own)
and sends the model JSON back over a pipe. Only the supervisor writes: progress into the job row,
then the model file and its sidecar (atomic write-then-rename) and one transaction that adds the
model row, makes it the set's current model and marks the job succeeded. A worker that dies before
that leaves nothing behind in the models folder, and the set's previous model untouched.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import logging
import multiprocessing
import os
import signal
import sqlite3
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from contextlib import closing
from pathlib import Path
from typing import Any

from common.data_folder import atomic_write, dumps, new_file_name
from recognition.classify.train import train_expression_model
from server import db
from server.disk import is_disk_full, keep_wal_index
from server.queries import jobs, models, sets
from server.storage import MODELS_DIR, code_version, remove_quietly

log = logging.getLogger("mimic.training")

POLL_S = 0.25  # how often a supervisor checks its worker when no message arrives
# What a 429 (queue full) suggests: a job on the default recogniser takes seconds to a minute.
RETRY_AFTER_S = 30
# Fractions of the progress bar for the coarse stages around the training call.
P_STARTED, P_LOADED, P_TRAINED, P_SAVED = 0.02, 0.1, 0.9, 1.0


TrainingFunction = Callable[..., Any]
"""``train_expression_model``'s signature (recordings, feature_schema=, neutral_label=, config=[, progress=]);
a module-level function, so the spawned worker can import it by name when it is pickled."""
DEFAULT_TRAINING_FUNCTION: TrainingFunction = train_expression_model


def _worker_main(conn: Any, train: TrainingFunction, payload: dict[str, Any]) -> None:
    """Entry point of the spawned worker: load, train, send the model JSON (or the error) back."""
    # Training is CPU-bound for seconds; keep the server process and the browser responsive.
    try:
        os.nice(5)
    except (AttributeError, OSError):
        pass

    def progress(fraction: float, stage: str) -> None:
        conn.send(("progress", float(fraction), str(stage)))

    try:
        import numpy as np

        from recognition.classify.model import model_to_json
        from recognition.classify.train import LabelledRecording, TrainConfig
        from server.storage import load_recording

        progress(P_STARTED, "loading recordings")
        recordings = []
        for item in payload["recordings"]:
            try:
                rec = load_recording(Path(payload["dataDir"]) / item["file"])
            except FileNotFoundError:
                raise RuntimeError(
                    f"recording {item['id']} was deleted or retaken while training; start training again"
                ) from None
            if rec.sha256() != item["sha256"]:
                raise RuntimeError(f"recording {item['id']} changed while training; start training again")
            x = rec.features(payload["blocks"])
            recordings.append(LabelledRecording(np.asarray(x), [item["label"]] * x.shape[0]))
        kwargs: dict[str, Any] = {
            "feature_schema": payload["featureSchema"],
            "neutral_label": payload["neutralLabel"],
            "config": TrainConfig(seed=payload["seed"]),
        }
        # train_expression_model has no progress hook yet; a training function that takes one gets it.
        if "progress" in inspect.signature(train).parameters:
            span = P_TRAINED - P_LOADED
            kwargs["progress"] = lambda f, stage="training": progress(P_LOADED + span * min(max(f, 0.0), 1.0), stage)
        progress(P_LOADED, "training ensembles and fitting the HMM")
        model = train(recordings, **kwargs)
        progress(P_TRAINED, "sending the model to the server")
        conn.send(("result", model_to_json(model)))
    except BaseException as exc:  # noqa: BLE001 - everything must reach the job record, not stderr only
        try:
            conn.send(("error", f"{type(exc).__name__}: {exc}"))
        except Exception:
            pass
    finally:
        conn.close()


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "no exit status"
    if code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


SINGLE_THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


class QueueFull(RuntimeError):
    """Every worker is busy and ``max_queued_jobs`` jobs already wait; the API answers 429."""

    def __init__(self, workers: int, waiting: int, limit: int) -> None:
        super().__init__(
            f"the training queue is full: {workers} training and {waiting} waiting for a worker "
            f"(max_queued_jobs / MIMIC_MAX_QUEUED_JOBS is {limit}); retry in {RETRY_AFTER_S} s"
        )
        self.retry_after_s = RETRY_AFTER_S


class JobRunner:
    """Runs training jobs in worker processes, at most ``max_workers`` at once.

    The queue is bounded: a job is taken only while fewer than ``max_workers + max_queued`` are running
    or waiting (:meth:`reserve`, then :meth:`submit`); the API turns :class:`QueueFull` into 429.

    For its lifetime (the server's) it also holds the connection that keeps SQLite's WAL index in
    place, so that reads still work when the data folder's disk is full (server/disk.py).
    """

    def __init__(self, data_dir: Path, db_path: Path, training_function: TrainingFunction, max_workers: int) -> None:
        self.data_dir = data_dir
        self.db_path = db_path
        self.training_function = training_function
        self.max_workers = max_workers
        self._pool = ThreadPoolExecutor(max_workers=max_workers, thread_name_prefix="mimic-train")
        self._lock = threading.Lock()
        self._futures: dict[int, Future] = {}
        self._processes: dict[int, multiprocessing.process.BaseProcess] = {}
        self._reserved = 0  # places claimed by requests whose job is not submitted yet
        self._pending: set[int] = set()  # their job ids, once the row is written (see track)
        self._closing = False
        self._wal_keeper = keep_wal_index(db_path)
        self._context = multiprocessing.get_context("spawn")  # fork would copy the server's threads and sockets
        # Workers inherit this: one BLAS thread each. Training's many small matrix products are up to
        # 40x slower when two BLAS threads fight other work (another job, the browser) for 2 cores.
        for var in SINGLE_THREAD_ENV:
            os.environ.setdefault(var, "1")

    # --- lifecycle ------------------------------------------------------------------------------

    @staticmethod
    def fail_interrupted(conn) -> int:
        """Mark jobs a previous server run left queued or running as failed; returns how many."""
        with db.transaction(conn):
            return jobs.fail_interrupted(conn)

    def reserve(self, max_queued: int) -> None:
        """Claim a place for one more job, or raise QueueFull (RuntimeError while shutting down).

        Called before the job's row is written; :meth:`submit` (``reserved=True``) or :meth:`release`
        gives the place back, so two requests at once cannot both take the last one.
        """
        with self._lock:
            if self._closing:
                raise RuntimeError("the server is shutting down")
            active = len(self._futures) + self._reserved
            if active >= self.max_workers + max_queued:
                raise QueueFull(self.max_workers, waiting=max(active - self.max_workers, 0), limit=max_queued)
            self._reserved += 1

    def track(self, job_id: int) -> None:
        """Note the job written in a reserved place (before its transaction commits), so that
        :meth:`is_tracked` counts it from then on."""
        with self._lock:
            self._pending.add(job_id)

    def release(self, job_id: int | None = None) -> None:
        """Give back a place :meth:`reserve` claimed for a job that was not created after all."""
        with self._lock:
            self._reserved = max(self._reserved - 1, 0)
            self._pending.discard(job_id)

    def is_tracked(self, job_id: int) -> bool:
        """Whether this runner is about to run, or runs, the job (a row left 'running' by a crash is not)."""
        with self._lock:
            return job_id in self._futures or job_id in self._pending

    def submit(self, job_id: int, *, reserved: bool = False) -> None:
        """Queue a job already recorded as 'queued' (in the place :meth:`reserve` claimed, when ``reserved``)."""
        with self._lock:
            if reserved:
                self._reserved = max(self._reserved - 1, 0)
                self._pending.discard(job_id)
            if self._closing:
                raise RuntimeError("the server is shutting down")
            self._futures[job_id] = self._pool.submit(self._run, job_id)

    def stop_jobs(self, job_ids: list[int]) -> None:
        """Stop these jobs' workers (their set is being deleted); queued ones never start."""
        with self._lock:
            for job_id in job_ids:
                future = self._futures.get(job_id)
                if future is not None:
                    future.cancel()
                process = self._processes.get(job_id)
                if process is not None and process.is_alive():
                    process.terminate()

    def close(self) -> None:
        """Fail queued jobs, stop running workers, and wait for the supervisors to record it."""
        with self._lock:
            self._closing = True
            cancelled = [job_id for job_id, future in self._futures.items() if future.cancel()]
            for process in self._processes.values():
                if process.is_alive():
                    process.terminate()
        for job_id in cancelled:
            self._finish_failed(job_id, "the server stopped before this job started; start training again")
        self._pool.shutdown(wait=True)
        if self._wal_keeper is not None:
            self._wal_keeper.close()

    # --- one job --------------------------------------------------------------------------------

    def _update(self, write: Callable[..., None], job_id: int, *args: Any) -> None:
        """One write to the job's row (a ``server.queries.jobs`` function), on its own connection."""
        with closing(db.connect(self.db_path)) as conn, db.transaction(conn):
            write(conn, job_id, *args)

    def _finish_failed(self, job_id: int, message: str) -> None:
        self._update(jobs.mark_failed, job_id, message)
        log.warning("training job failed", extra={"fields": {"job_id": job_id, "error": message}})

    def _run(self, job_id: int) -> None:
        try:
            self._supervise(job_id)
        except Exception as exc:  # the job must end in a final state whatever went wrong here
            if is_disk_full(exc):
                message = "the data folder's disk is full, so the model could not be saved; free space and train again"
            else:
                log.exception("training supervisor crashed")
                message = f"internal error while supervising the worker: {type(exc).__name__}: {exc}"
            try:
                self._finish_failed(job_id, message)
            except Exception:  # e.g. the disk is still full: the next start marks the job failed
                log.exception("could not record the training job's failure")
        finally:
            with self._lock:
                self._futures.pop(job_id, None)
                self._processes.pop(job_id, None)

    def _supervise(self, job_id: int) -> None:
        with closing(db.connect(self.db_path)) as conn:
            row = jobs.get(conn, job_id)
        if row is None or row["status"] != "queued":
            return  # its set was deleted meanwhile
        payload = {**json.loads(row["config"]), "dataDir": str(self.data_dir)}

        receiver, sender = self._context.Pipe(duplex=False)
        process = self._context.Process(
            target=_worker_main, args=(sender, self.training_function, payload), name=f"mimic-train-{job_id}", daemon=True
        )
        with self._lock:
            if self._closing:
                self._finish_failed(job_id, "the server stopped before this job started; start training again")
                return
            process.start()
            self._processes[job_id] = process
        sender.close()  # so the receiver sees EOF as soon as the worker is gone
        self._update(jobs.mark_running, job_id, process.pid)
        stage, result, error = "starting the worker process", None, None
        with receiver:
            while True:
                try:
                    if not receiver.poll(POLL_S):
                        if not process.is_alive() and not receiver.poll(0):
                            break
                        continue
                    kind, *body = receiver.recv()
                except (EOFError, OSError):
                    break
                if kind == "progress":
                    fraction, stage = body
                    self._update(jobs.set_progress, job_id, fraction, stage)
                elif kind == "result":
                    result = body[0]
                elif kind == "error":
                    error = body[0]
        process.join(timeout=10)
        if result is not None:
            self._store(job_id, payload, result)
        elif error is not None:
            self._finish_failed(job_id, f"training failed during {stage!r}: {error}; the set keeps its previous model")
        elif self._closing:
            self._finish_failed(job_id, "the server stopped during training; nothing was saved, start training again")
        else:
            self._finish_failed(
                job_id,
                f"the training worker (pid {process.pid}) died with {_describe_exit(process.exitcode)} during "
                f"{stage!r}; nothing was saved and the set keeps its previous model",
            )

    def _store(self, job_id: int, payload: dict[str, Any], document: dict[str, Any]) -> None:
        from recognition.classify.model import model_from_json

        self._update(jobs.set_progress, job_id, 0.95, "saving the model")
        model = model_from_json(document)  # never make a model current that a client cannot load
        data = dumps(document)
        created = db.now_iso()
        metadata = {
            "format": "mimic.expression-model-metadata",
            "version": 1,
            "labels": list(model.labels),
            "featureSchema": model.feature_schema,
            "featureSchemaVersion": payload["featureSchemaVersion"],
            "featureBlocks": payload["blocks"],
            "trainingDataHash": payload["trainingDataHash"],
            "codeVersion": code_version(),
            "modelSha256": hashlib.sha256(data).hexdigest(),
            "createdAt": created,
            "trainedWith": document.get("trainedWith", {}),
        }
        stored = store_model(self.data_dir, self.db_path, payload["setId"], data, metadata, job_id=job_id)
        if stored is None:
            return  # the set (and with it this job) was deleted during training
        log.info("training job succeeded", extra={"fields": {"job_id": job_id, "model_id": stored}})


def active_jobs_of_set(conn: sqlite3.Connection, set_id: int) -> list[sqlite3.Row]:
    """The set's jobs the database has as queued or running, oldest first."""
    return conn.execute(
        "SELECT id, status FROM training_jobs WHERE set_id = ? AND status IN ('queued', 'running') ORDER BY id",
        (set_id,),
    ).fetchall()


def write_model_files(data_dir: Path, data: bytes, metadata: dict[str, Any]) -> tuple[str, str]:
    """Write a model file and its sidecar atomically under fresh names; returns their relative paths."""
    model_file = new_file_name(MODELS_DIR, ".json")
    meta_file = model_file.removesuffix(".json") + ".meta.json"
    try:
        atomic_write(data_dir / model_file, data)
        atomic_write(data_dir / meta_file, dumps(metadata))
    except BaseException:
        remove_quietly(data_dir, model_file, meta_file)
        raise
    return model_file, meta_file


def store_model(
    data_dir: Path, db_path: Path, set_id: int, data: bytes, metadata: dict[str, Any], *, job_id: int | None
) -> int | None:
    """Store a trained model: files first, then one transaction that adds its row, makes it the set's
    current model and (for a job) marks the job succeeded. Returns the model id, None if the set is gone.

    On any failure the files are removed again, so a model is either fully stored or not at all.
    """
    files = write_model_files(data_dir, data, metadata)
    try:
        with closing(db.connect(db_path)) as conn, db.transaction(conn):
            if sets.get(conn, set_id) is None:
                remove_quietly(data_dir, *files)
                return None
            model_id = models.insert(conn, set_id, files, len(data), metadata, job_id)
            if job_id is not None:
                jobs.mark_succeeded(conn, job_id, model_id)
            return model_id
    except BaseException:
        remove_quietly(data_dir, *files)
        raise
