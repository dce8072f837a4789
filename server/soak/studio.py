"""One soak client: the requests of a studio session, and a ledger of what the server acknowledged.

Each client owns an expression set (neutral plus two expressions) and records takes. Every turn it
picks one operation (weights in :data:`OPERATIONS`): append the next second of frames to its take
(starting one, finishing it after 2-5 chunks), list takes, read one of its takes, ask for health,
read its set, upload (or, once it has three per expression, retake) a recording, start or follow a
training job; once per session it imports a take file. Bodies are what the browser sends (the
take format's vector frames, 478 landmarks each; recordings of 12 frames of the set's features).

Only a 2xx answer enters the :class:`Ledger`; the verifier checks each entry after the last restart.
A request that was dropped by a kill and then refused because it had been applied (a finish
answered 409 "already finished", an expression answered 409 "already has") is confirmed by reading
the state back: that read is the acknowledgment.
"""

from __future__ import annotations

import asyncio
import copy
import json
import random
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from recognition.features.schema import FEATURE_SCHEMA_VERSION, block_size
from server.api.schemas import RecordingData
from server.recordings import parse_recording
from server.soak.http import Response, Session, Stats, Stopped
from server.take_format import js_number, serialize_take, vector_take

BLOCKS = ["eq5", "mesh", "blendshapes"]  # the default set: 103 values a frame
EXPRESSIONS = ["wink", "smile"]
LABELS = ["neutral", "wink", "tongue out"]  # the vector take's recognizer
FRAME_MS = 33.333
RECORDING_FRAMES = 12  # above min_frames_per_expression (10): one recording each makes a set trainable
RECORDINGS_PER_EXPRESSION = 3  # then a "record" turn retakes one instead
CHUNKS_PER_TAKE = (2, 5)
OPERATIONS = {
    "append": 6,
    "list takes": 3,
    "get take": 1,
    "health": 1,
    "get set": 1,
    "record": 2,
    "train": 2,
}
IMPORT_TURN = (2, 12)  # the session's one import happens at a random turn in this range
FINAL_JOB = ("succeeded", "failed")

_TEMPLATE = vector_take()


def _frame_rest(frame: dict[str, Any]) -> str:
    rest = {k: v for k, v in frame.items() if k not in ("tMs", "label")}
    return json.dumps(rest, separators=(",", ":"), allow_nan=False)[1:]  # without the opening brace


_FACE_FRAMES = [_frame_rest(_TEMPLATE["frames"][0]), _frame_rest(_TEMPLATE["frames"][1])]


def frame_t_ms(i: int) -> float:
    return round(i * FRAME_MS, 3)


def frame_label(i: int, chunk: int) -> str:
    return LABELS[(i // chunk) % len(LABELS)]


def chunk_body(first: int, count: int, chunk: int) -> bytes:
    """``{"frames": [...]}`` with frames first … first+count-1 (two template frames with a face)."""
    parts = [
        f'{{"tMs":{js_number(frame_t_ms(i))},"label":"{frame_label(i, chunk)}",{_FACE_FRAMES[i % 2]}'
        for i in range(first, first + count)
    ]
    return ('{"frames":[' + ",".join(parts) + "]}").encode()


def take_create_body(name: str) -> bytes:
    recognizer = {**_TEMPLATE["recognizer"], "labels": LABELS}
    body = {
        "name": name,
        "source": {"kind": "camera", "label": "soak camera", "widthPx": 640, "heightPx": 480},
        "fps": 30,
        "character": {"kind": "cutout", "id": "fox"},
        "recognizer": recognizer,
    }
    return json.dumps(body).encode()


def finish_body(frames: int) -> tuple[bytes, float]:
    duration = round(frames * FRAME_MS, 3)
    split = round(duration / 2, 3)
    track = {
        "labels": LABELS,
        "segments": [{"startMs": 0, "endMs": split, "label": "neutral"}, {"startMs": split, "endMs": duration, "label": "wink"}],
        "origin": "live",
        "modelId": _TEMPLATE["recognizer"]["modelId"],
    }
    return json.dumps({"fps": 30, "durationMs": duration, "track": track}).encode(), duration


def import_body(name: str) -> bytes:
    take = copy.deepcopy(_TEMPLATE)
    take["name"] = name
    return serialize_take(take).encode()


IMPORT_FRAMES = [f["tMs"] for f in _TEMPLATE["frames"]]


# --- what the server acknowledged -------------------------------------------------------------------


@dataclass
class TakeAck:
    id: int
    name: str
    chunk: int
    frames: int = 0  # frames 0 … frames-1 acknowledged (as chunk_body makes them)
    finished_ms: float | None = None  # durationMs of an acknowledged finish
    imported: bool = False


@dataclass
class RecordingAck:
    id: int
    expression_id: int
    sha256: set[str]  # what the stored one may be: the acknowledged hash, or an unacknowledged retake's


@dataclass
class JobAck:
    id: int
    set_id: int
    status: str = "queued"  # the last status read
    model_id: int | None = None  # set once the job was read as succeeded
    kills_at_start: int = 0


@dataclass
class Ledger:
    takes: dict[int, TakeAck] = field(default_factory=dict)
    sets: dict[int, set[int]] = field(default_factory=dict)  # set id -> acknowledged expression ids
    recordings: dict[int, RecordingAck] = field(default_factory=dict)
    jobs: dict[int, JobAck] = field(default_factory=dict)


@dataclass
class Shared:
    """What the clients coordinate on: the training budget, and how many kills happened so far."""

    jobs_target: int
    max_active: int = 2  # the server's training_workers
    active: int = 0
    started: int = 0
    succeeded: int = 0
    interrupted: int = 0
    failed: int = 0
    kills: int = 0

    def may_start(self) -> bool:
        return self.active < self.max_active and self.succeeded < self.jobs_target and self.started < 3 * self.jobs_target


def recording_sha256(body: bytes) -> str:
    """The hash the server stores for a recording body (the canonical content's)."""
    return parse_recording(RecordingData.model_validate_json(body), BLOCKS).sha256()


class StudioClient:
    def __init__(self, index: int, session: Session, stats: Stats, shared: Shared, seed: int, chunk: int) -> None:
        self.index = index
        self.http = session
        self.stats = stats
        self.shared = shared
        self.rng = random.Random(f"{seed}:{index}")
        self.np_rng = np.random.default_rng([seed, index])
        self.chunk = chunk
        self.ledger = Ledger()
        self.set_id: int | None = None
        self.expressions: list[tuple[int, str]] = []  # (id, name), neutral first
        self.centres: dict[int, np.ndarray] = {}
        self.by_expression: dict[int, list[int]] = {}  # expression id -> acknowledged recording ids
        self.take: TakeAck | None = None
        self.take_chunks = 0
        self.job: JobAck | None = None
        self.turn = 0
        self.import_turn = self.rng.randint(*IMPORT_TURN)
        self._ops = list(OPERATIONS)
        self._weights = [OPERATIONS[o] for o in self._ops]

    # --- the session ------------------------------------------------------------------------------

    async def run(self, stopping: asyncio.Event) -> None:
        try:
            await self.setup()
            while not stopping.is_set():
                self.turn += 1
                if self.turn == self.import_turn:
                    await self.import_take()
                    continue
                op = self.rng.choices(self._ops, self._weights)[0]
                await getattr(self, "op_" + op.replace(" ", "_"))()
        except Stopped:
            pass
        finally:
            self.http.close()

    async def _post(self, op: str, path: str, body: bytes | None = None) -> Response:
        return await self.http.request(op, "POST", path, body)

    async def setup(self) -> None:
        body = json.dumps({"name": f"soak client {self.index}", "featureBlocks": BLOCKS}).encode()
        res = await self._post("create set", "/api/sets", body)
        if not res.ok:
            return
        created = res.json()
        self.set_id = created["id"]
        neutral = created["expressions"][0]
        self.expressions = [(neutral["id"], neutral["name"])]
        self.ledger.sets[self.set_id] = {neutral["id"]}
        for name in EXPRESSIONS:
            res = await self._post("create expression", f"/api/sets/{self.set_id}/expressions", json.dumps({"name": name}).encode())
            if res.ok:
                expression_id = res.json()["id"]
            elif res.status == 409 and res.dropped_before:
                # The first try was applied before the kill: read it back.
                got = await self.http.request("get set", "GET", f"/api/sets/{self.set_id}")
                found = [e["id"] for e in got.json()["expressions"] if e["name"] == name] if got.ok else []
                if not found:
                    continue
                expression_id = found[0]
            else:
                continue
            self.expressions.append((expression_id, name))
            self.ledger.sets[self.set_id].add(expression_id)
        dim = sum(block_size(b) for b in BLOCKS)
        for k, (expression_id, _) in enumerate(self.expressions):
            self.centres[expression_id] = np.zeros(dim) if k == 0 else self.np_rng.normal(0, 3, dim)
            self.by_expression[expression_id] = []

    # --- takes ------------------------------------------------------------------------------------

    async def op_append(self) -> None:
        if self.take is None:
            res = await self._post("create take", "/api/takes", take_create_body(f"soak {self.index}.{self.turn}"))
            if not res.ok:
                return
            summary = res.json()
            self.take = TakeAck(summary["id"], summary["name"], self.chunk)
            self.ledger.takes[self.take.id] = self.take
            self.take_chunks = self.rng.randint(*CHUNKS_PER_TAKE)
            return
        take = self.take
        if take.frames >= self.take_chunks * self.chunk:
            await self._finish(take)
            return
        res = await self._post("append frames", f"/api/takes/{take.id}/frames", chunk_body(take.frames, self.chunk, self.chunk))
        if res.ok:
            count = res.json()["frameCount"]
            if count != take.frames + self.chunk:
                self.stats.surprise("wrong frame count", f"take {take.id}: {count} frames after appending {take.frames}+{self.chunk}")
            take.frames = max(take.frames, min(count, take.frames + self.chunk))
        elif res.status == 409:
            self.take = None  # the take cannot go on (e.g. finished elsewhere): start another

    async def _finish(self, take: TakeAck) -> None:
        body, duration = finish_body(take.frames)
        res = await self._post("finish take", f"/api/takes/{take.id}/finish", body)
        if res.ok:
            take.finished_ms = duration
        elif res.status == 409 and res.dropped_before:
            listed = await self.http.request("list takes", "GET", "/api/takes")
            if listed.ok and any(t["id"] == take.id and t["status"] == "ready" for t in listed.json()):
                take.finished_ms = duration
        self.take = None

    async def op_list_takes(self) -> None:
        await self.http.request("list takes", "GET", "/api/takes")

    async def op_get_take(self) -> None:
        readable = [t for t in self.ledger.takes.values() if t.frames or t.imported]
        if readable:
            await self.http.request("get take", "GET", f"/api/takes/{self.rng.choice(readable).id}")
        else:
            await self.op_list_takes()

    async def import_take(self) -> None:
        name = f"soak import {self.index}"
        res = await self.http.request("import take", "POST", "/api/takes/import", import_body(name))
        if res.ok:
            summary = res.json()
            self.ledger.takes[summary["id"]] = TakeAck(summary["id"], name, self.chunk, imported=True)

    # --- health and the set -----------------------------------------------------------------------

    async def op_health(self) -> None:
        await self.http.request("health", "GET", "/api/health")

    async def op_get_set(self) -> None:
        if self.set_id is None:
            await self.http.request("list sets", "GET", "/api/sets")
        else:
            await self.http.request("get set", "GET", f"/api/sets/{self.set_id}")

    def _recording_body(self, expression_id: int) -> bytes:
        centre = self.centres[expression_id]
        t0 = float(self.rng.randint(0, 10**6))
        frames = []
        for i in range(RECORDING_FRAMES):
            x = centre + self.np_rng.normal(0, 0.3, centre.shape)
            features, at = {}, 0
            for name in BLOCKS:
                features[name] = [round(float(v), 6) for v in x[at : at + block_size(name)]]
                at += block_size(name)
            frames.append({"timestampMs": t0 + i * 33.3, "features": features})
        return json.dumps({"featureSchemaVersion": FEATURE_SCHEMA_VERSION, "frames": frames}).encode()

    async def op_record(self) -> None:
        if not self.expressions:
            await self.op_get_set()
            return
        # As a user does: each expression once first (then the set can be trained), then any of them.
        fewest = min(len(self.by_expression[e]) for e, _ in self.expressions)
        expression_id, _ = self.rng.choice([x for x in self.expressions if len(self.by_expression[x[0]]) == fewest])
        ids = self.by_expression[expression_id]
        body = self._recording_body(expression_id)
        if len(ids) < RECORDINGS_PER_EXPRESSION:
            res = await self._post("upload recording", f"/api/expressions/{expression_id}/recordings", body)
            if res.ok:
                rec = res.json()
                self.ledger.recordings[rec["id"]] = RecordingAck(rec["id"], expression_id, {rec["sha256"]})
                ids.append(rec["id"])
            return
        if self.job is not None:
            # A retake while training would fail the job ("recording changed while training").
            await self.op_get_set()
            return
        ack = self.ledger.recordings[self.rng.choice(ids)]
        pending = recording_sha256(body)
        try:
            res = await self.http.request("retake recording", "PUT", f"/api/recordings/{ack.id}", body)
        except Stopped:
            ack.sha256.add(pending)  # it may have been stored before the run ended
            raise
        if res.ok:
            ack.sha256 = {res.json()["sha256"]}
        elif res.dropped_before:
            ack.sha256.add(pending)

    # --- training ---------------------------------------------------------------------------------

    def _trainable(self) -> bool:
        return len(self.expressions) >= 2 and all(self.by_expression[e] for e, _ in self.expressions)

    async def op_train(self) -> None:
        if self.job is not None:
            await self._follow_job(self.job)
        elif self.set_id is not None and self._trainable() and self.shared.may_start():
            self.shared.active += 1  # held while the request is out, so the clients never overshoot
            try:
                res = await self.http.request("start training", "POST", f"/api/sets/{self.set_id}/jobs")
            except BaseException:
                self.shared.active -= 1
                raise
            if res.ok:
                job = res.json()
                self.job = JobAck(job["id"], self.set_id, job["status"], kills_at_start=self.shared.kills)
                self.ledger.jobs[job["id"]] = self.job
                self.shared.started += 1
            else:
                self.shared.active -= 1
        else:
            await self.op_get_set()

    async def _follow_job(self, job: JobAck) -> None:
        res = await self.http.request("get job", "GET", f"/api/jobs/{job.id}")
        if not res.ok:
            return
        state = res.json()
        job.status = state["status"]
        if job.status not in FINAL_JOB:
            return
        self.job = None
        self.shared.active -= 1
        if job.status == "succeeded":
            job.model_id = state["modelId"]
            self.shared.succeeded += 1
        elif self.shared.kills > job.kills_at_start:
            self.shared.interrupted += 1  # a kill stopped it: the restarted server marks it failed
        else:
            self.shared.failed += 1
            self.stats.surprise("training failed", f"job {job.id}: {state.get('error')}")
