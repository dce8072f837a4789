"""After the last, clean restart: is everything the server acknowledged still there, unchanged?

Through the API, as a client would read it back:

* takes — every created or imported take is listed; every acknowledged frame is in the take, in
  order, with its time and label (frames past the acknowledged ones may be there too: a chunk
  whose answer the kill cut off); a take whose finish was acknowledged is "ready" with its duration;
  an imported take has the file's frames;
* sets and expressions — every created one, with its id;
* recordings — every uploaded one, with the hash of its last acknowledged upload or retake (or of
  a retake whose answer was lost), and its frames readable;
* training jobs — every accepted job exists and is final; one read as "succeeded" still is, and its
  model is there with a document whose sha256 is the one its metadata records.

Then, on the database file once the server has stopped: every file a row names exists (recordings,
models, a take's header and at least its committed frame bytes).
"""

from __future__ import annotations

import hashlib
import sqlite3
from collections import defaultdict
from contextlib import closing
from pathlib import Path

from server.soak.http import Session
from server.soak.studio import IMPORT_FRAMES, Ledger, frame_label, frame_t_ms
from server.takes import FRAMES_FILE, HEADER_FILE, take_folder

KINDS = ("takes", "frames", "finished takes", "imports", "sets", "expressions", "recordings", "training jobs", "models")
MAX_LISTED_LOSSES = 40


class Tally:
    def __init__(self) -> None:
        self.checked: dict[str, int] = defaultdict(int)
        self.lost: dict[str, int] = defaultdict(int)
        self.losses: list[str] = []

    def check(self, kind: str, ok: bool, what: str, count: int = 1, lost: int | None = None) -> None:
        self.checked[kind] += count
        missing = (0 if ok else count) if lost is None else lost
        if missing:
            self.lost[kind] += missing
            if len(self.losses) < MAX_LISTED_LOSSES:
                self.losses.append(f"{kind}: {what}")

    def as_dict(self) -> dict[str, dict[str, int]]:
        return {k: {"checked": self.checked[k], "lost": self.lost[k]} for k in KINDS if self.checked[k] or self.lost[k]}


async def verify_api(http: Session, ledgers: list[Ledger]) -> Tally:
    tally = Tally()
    res = await http.request("verify", "GET", "/api/takes")
    listed = {t["id"]: t for t in res.json()} if res.ok else {}
    for ledger in ledgers:
        for take in ledger.takes.values():
            await _check_take(http, tally, take, listed.get(take.id), res.status)
        for set_id, expression_ids in ledger.sets.items():
            got = await http.request("verify", "GET", f"/api/sets/{set_id}")
            tally.check("sets", got.ok, f"set {set_id}: {got.status}")
            present = {e["id"] for e in got.json()["expressions"]} if got.ok else set()
            for expression_id in sorted(expression_ids):
                tally.check("expressions", expression_id in present, f"expression {expression_id} of set {set_id}")
        for rec in ledger.recordings.values():
            got = await http.request("verify", "GET", f"/api/recordings/{rec.id}")
            frames = await http.request("verify", "GET", f"/api/recordings/{rec.id}/frames") if got.ok else None
            ok = got.ok and got.json()["sha256"] in rec.sha256 and frames is not None and frames.ok
            detail = got.json()["sha256"][:12] if got.ok else got.status
            tally.check("recordings", ok, f"recording {rec.id}: {detail} (frames {frames.status if frames else '-'})")
        for job in ledger.jobs.values():
            await _check_job(http, tally, job)
    return tally


async def _check_take(http: Session, tally: Tally, take, summary: dict | None, list_status: int) -> None:
    where = "is not listed" if list_status == 200 else f"cannot be listed (GET /api/takes answered {list_status})"
    tally.check("takes", summary is not None, f"take {take.id} ({take.name!r}) {where}")
    if not (take.frames or take.imported):
        return
    got = await http.request("verify", "GET", f"/api/takes/{take.id}")
    doc = got.json() if got.ok else {}
    frames = doc.get("frames", [])
    if take.imported:
        ok = got.ok and [f["tMs"] for f in frames] == IMPORT_FRAMES and (summary is None or summary["status"] == "ready")
        tally.check("imports", ok, f"take {take.id}: GET answered {got.status}, {len(frames)} frames")
        return
    matched = 0
    for i, frame in enumerate(frames[: take.frames]):
        if frame["tMs"] != frame_t_ms(i) or frame.get("label") != frame_label(i, take.chunk):
            break
        matched = i + 1
    tally.check("frames", matched == take.frames,
                f"take {take.id}: {matched} of {take.frames} acknowledged frames (GET answered {got.status})",
                count=take.frames, lost=take.frames - matched)  # fmt: skip
    if take.finished_ms is not None:
        duration = doc.get("durationMs")
        ok = duration is not None and abs(duration - take.finished_ms) < 1e-6 and (summary is None or summary["status"] == "ready")
        status = summary["status"] if summary else "?"
        tally.check("finished takes", ok, f"take {take.id}: {status}, {duration} ms (finished with {take.finished_ms} ms)")


async def _check_job(http: Session, tally: Tally, job) -> None:
    got = await http.request("verify", "GET", f"/api/jobs/{job.id}")
    state = got.json() if got.ok else {}
    tally.check("training jobs", got.ok and state.get("status") in ("succeeded", "failed"), f"job {job.id}: {got.status} {state.get('status')}")
    if job.model_id is None:
        return
    ok = state.get("status") == "succeeded" and state.get("modelId") == job.model_id
    model = await http.request("verify", "GET", f"/api/models/{job.model_id}")
    document = await http.request("verify", "GET", f"/api/models/{job.model_id}/document")
    if model.ok and document.ok:
        ok = ok and hashlib.sha256(document.body).hexdigest() == model.json()["metadata"]["modelSha256"]
    else:
        ok = False
    tally.check("models", ok, f"model {job.model_id} of job {job.id}: model {model.status}, document {document.status}")


def storage_problems(data_dir: Path, db_path: Path) -> list[str]:
    """Rows naming files that are not there (read from the database with the server stopped)."""
    problems = []
    with closing(sqlite3.connect(db_path)) as conn:
        for (file,) in conn.execute("SELECT file FROM recordings"):
            if not (data_dir / file).is_file():
                problems.append(f"recording file {file} is missing")
        for file, meta in conn.execute("SELECT file, meta_file FROM models"):
            problems += [f"model file {f} is missing" for f in (file, meta) if not (data_dir / f).is_file()]
        for take_id, frames_bytes in conn.execute("SELECT id, frames_bytes FROM takes"):
            folder = take_folder(data_dir, take_id)
            if not (folder / HEADER_FILE).is_file():
                problems.append(f"take {take_id}: {HEADER_FILE} is missing")
            size = (folder / FRAMES_FILE).stat().st_size if (folder / FRAMES_FILE).exists() else 0
            if size < frames_bytes:
                problems.append(f"take {take_id}: {FRAMES_FILE} has {size} bytes, {frames_bytes} committed")
    return problems
