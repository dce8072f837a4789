"""The soak run: start the server, run the clients, kill and restart it, then stop, restart and verify."""

from __future__ import annotations

import asyncio
import math
import random
import resource
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from server.soak.http import Session, Stats, Stopped
from server.soak.server_process import START_TIMEOUT_S, STOP_TIMEOUT_S, ServerFailed, ServerProcess, free_port, integrity_check
from server.soak.studio import Shared, StudioClient
from server.soak.verify import storage_problems, verify_api

MIN_UP_S = 0.5  # a kill waits until the server has served this long since its restart
TAIL_S = 1.0  # clients go on at least this long after the last restart
STOP_GRACE_S = 15.0  # after the run, how long a client may take to finish the request it is in


class SoakTimeout(RuntimeError):
    """The run went past ``Options.deadline_s``."""


@dataclass(frozen=True)
class Options:
    seconds: float = 60.0
    clients: int = 16
    kills: int | None = None  # None: one per 10 s
    seed: int = 1
    jobs: int | None = None  # training jobs to see succeed; None: one per 15 s
    chunk_frames: int = 30  # frames per append (one second at 30 fps)
    keep: bool = False  # keep the data folder (it is kept anyway when something failed)
    work_dir: Path | None = None  # where the data folder goes (default: the system's temp folder)
    deadline_s: float | None = None  # give the whole run up (an error) after this long
    start_timeout_s: float = START_TIMEOUT_S  # a start that takes longer fails the run

    @property
    def kill_count(self) -> int:
        return self.kills if self.kills is not None else max(1, round(self.seconds / 10))

    @property
    def job_count(self) -> int:
        return self.jobs if self.jobs is not None else max(1, round(self.seconds / 15))


def kill_schedule(options: Options, rng: random.Random) -> list[float]:
    """One random moment in each of ``kills`` equal slots of the middle 80 % of the run (seconds from its start)."""
    n = options.kill_count
    if n == 0:
        return []
    lo, span = 0.1 * options.seconds, 0.8 * options.seconds / n
    return [lo + k * span + rng.random() * span for k in range(n)]


def percentile(sorted_values: list[float], p: float) -> float | None:
    """Nearest-rank percentile of an ascending list (None when empty)."""
    if not sorted_values:
        return None
    rank = max(1, math.ceil(p / 100 * len(sorted_values)))
    return sorted_values[rank - 1]


def _own_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def _ms(v: float | None) -> float | None:
    return None if v is None else round(v, 2)


async def _sleep_watching(server: ServerProcess, seconds: float, stats: Stats) -> None:
    """Sleep; a server that exits by itself meanwhile (no kill) is an unexpected failure, started again."""
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0:
        await asyncio.sleep(min(left, 0.25))
        proc = server.proc
        if proc is not None and proc.poll() is not None:
            stats.surprise("server exited by itself", f"exit status {proc.returncode}: {server.log_tail(5)}")
            server.kill()  # its training workers, if any
            await asyncio.to_thread(server.start)


async def _supervise(
    server: ServerProcess, schedule: list[float], t0: float, options: Options, shared: Shared, stats: Stats
) -> list[dict[str, Any]]:
    kills: list[dict[str, Any]] = []
    up_since = time.monotonic()
    for at in schedule:
        now = time.monotonic()
        await _sleep_watching(server, max(t0 + at - now, up_since + MIN_UP_S - now, 0), stats)
        killed_at = time.monotonic()
        await asyncio.to_thread(server.kill)
        shared.kills += 1
        problems = await asyncio.to_thread(integrity_check, server.db_path, on_copy=True)
        entry: dict[str, Any] = {"at_s": round(killed_at - t0, 2), "integrity": problems or "ok"}
        kills.append(entry)
        try:
            entry["restart_s"] = round(await asyncio.to_thread(server.start), 2)
        except ServerFailed as exc:
            entry["restart_error"] = str(exc)
            return kills
        entry["down_s"] = round(time.monotonic() - killed_at, 2)
        up_since = time.monotonic()
    now = time.monotonic()
    await _sleep_watching(server, max(t0 + options.seconds - now, up_since + TAIL_S - now, 0), stats)
    return kills


async def _watch(server: ServerProcess, gone: asyncio.Event) -> None:
    """Set ``gone`` if the server exits while the checks talk to it (they would wait for it forever)."""
    while server.proc is not None and server.proc.poll() is None:
        await asyncio.sleep(0.5)
    gone.set()


async def _run(options: Options, workdir: Path) -> dict[str, Any]:
    server = ServerProcess(workdir / "data", free_port(), workdir / "server.log", start_timeout_s=options.start_timeout_s)
    try:
        if options.deadline_s is None:
            return await _soak(options, server)
        try:
            return await asyncio.wait_for(_soak(options, server), options.deadline_s)
        except TimeoutError:
            raise SoakTimeout(f"the soak did not finish within {options.deadline_s:g} s; server log:\n{server.log_tail()}") from None
    finally:
        server.kill()  # only does something when the run broke off


async def _soak(options: Options, server: ServerProcess) -> dict[str, Any]:
    rng = random.Random(options.seed)
    data_dir = server.data_dir
    summary: dict[str, Any] = {
        "seconds": options.seconds, "clients": options.clients, "seed": options.seed,
        "chunk_frames": options.chunk_frames, "port": server.port,
    }  # fmt: skip
    first_start = await asyncio.to_thread(server.start)
    stats, shared = Stats(), Shared(jobs_target=options.job_count)
    stopping, abort = asyncio.Event(), asyncio.Event()
    clients = [
        StudioClient(i, Session(server.port, stats, abort), stats, shared, options.seed, options.chunk_frames)
        for i in range(options.clients)
    ]
    t0 = time.monotonic()
    tasks = [asyncio.create_task(c.run(stopping), name=f"client {c.index}") for c in clients]
    try:
        kills = await _supervise(server, kill_schedule(options, rng), t0, options, shared, stats)
    except BaseException:  # given up (the deadline, Ctrl-C) or the supervisor broke: stop the clients now
        abort.set()
        for task in tasks:
            task.cancel()
        raise
    stopping.set()
    elapsed = time.monotonic() - t0
    # The clients finish the request they are in.
    _, pending = await asyncio.wait(tasks, timeout=STOP_GRACE_S)
    if pending:
        abort.set()  # a client still retrying (server down for good?) gives up
        await asyncio.wait(pending, timeout=5)
    for task in tasks:
        if not task.done():
            task.cancel()
        elif not task.cancelled() and task.exception() is not None:
            exc = task.exception()
            stats.surprise("client crashed", f"{task.get_name()}: {type(exc).__name__}: {exc}")
    restart_failed = any("restart_error" in k for k in kills)

    # The end: a clean stop (SIGTERM), a clean start, the check through the API, a clean stop again.
    summary["clean_stop"] = await asyncio.to_thread(server.stop)
    tally, verify_stats = None, Stats()
    try:
        await asyncio.to_thread(server.start)
        gone = asyncio.Event()
        watchdog = asyncio.create_task(_watch(server, gone))
        verifier = Session(server.port, verify_stats, gone, timeout_s=120.0)
        try:
            tally = await verify_api(verifier, [c.ledger for c in clients])
        except Stopped:
            summary["final_start_error"] = f"the server died during the checks:\n{server.log_tail()}"
        finally:
            verifier.close()
            watchdog.cancel()
    except ServerFailed as exc:
        summary["final_start_error"] = str(exc)
    summary["verify_unexpected"] = [f"{n} x {message}" for message, n in verify_stats.samples.most_common()]
    summary["clean_stop"] = await asyncio.to_thread(server.stop) and summary["clean_stop"]
    integrity = await asyncio.to_thread(integrity_check, server.db_path, on_copy=False)
    storage = await asyncio.to_thread(storage_problems, data_dir, server.db_path)

    every = sorted(v for values in stats.latencies_ms.values() for v in values)
    operations = {}
    for op, values in sorted(stats.latencies_ms.items()):
        values = sorted(values)
        operations[op] = {"count": len(values), "p50_ms": _ms(percentile(values, 50)), "p95_ms": _ms(percentile(values, 95))}
    after_kill = [k for k in kills if k["integrity"] != "ok"]
    items = tally.as_dict() if tally else {}
    summary.update(
        {
            "elapsed_s": round(elapsed, 2),
            # CPU the soak's own process used (the clients and the checks): on a small machine it shares the cores.
            "soak_cpu_s": round(_own_cpu_s(), 1),
            "first_start_s": round(first_start, 2),
            "requests": len(every),
            "requests_per_s": round(len(every) / elapsed, 1) if elapsed else 0.0,
            "latency_ms": {p: _ms(percentile(every, q)) for p, q in (("p50", 50), ("p95", 95), ("p99", 99), ("max", 100))},
            "operations": operations,
            "errors": dict(sorted(stats.errors.items())),
            "errors_by_operation": {kind: {op: n for (k, op), n in sorted(stats.errors_by_op.items()) if k == kind} for kind in sorted(stats.errors)},
            "unexpected": dict(sorted(stats.unexpected.items())),
            "unexpected_samples": [f"{n} x {message}" for message, n in stats.samples.most_common()],
            "kills_requested": options.kill_count,
            "kills_survived": sum(1 for k in kills if "restart_s" in k),
            "kills": kills,
            "training_jobs": {"target": shared.jobs_target, "started": shared.started, "succeeded": shared.succeeded,
                              "interrupted_by_kill": shared.interrupted, "failed": shared.failed},  # fmt: skip
            "items": items,
            "items_checked": sum(v["checked"] for v in items.values()),
            "items_lost": sum(v["lost"] for v in items.values()) if tally else None,
            "losses": tally.losses if tally else [],
            "integrity_check": integrity or "ok",
            "integrity_after_kills": "ok" if not after_kill else [k["integrity"] for k in after_kill],
            "storage_check": storage or "ok",
        }
    )
    failures = []
    if tally is None:
        failures.append("the final restart failed, nothing could be verified")
    elif summary["items_lost"]:
        failures.append(f"{summary['items_lost']} acknowledged items lost")
    if integrity or after_kill:
        failures.append("the database failed integrity_check")
    if storage:
        failures.append("rows name files that are missing")
    if restart_failed or summary["kills_survived"] < options.kill_count:
        failures.append(f"survived {summary['kills_survived']} of {options.kill_count} kills")
    if stats.unexpected:
        failures.append(f"{sum(stats.unexpected.values())} unexpected answers")
    if not summary["clean_stop"]:
        failures.append(f"a clean stop (SIGTERM) did not end the server within {STOP_TIMEOUT_S:.0f} s")
    summary["failures"] = failures
    summary["ok"] = not failures
    return summary


def run_soak(options: Options) -> dict[str, Any]:
    """Run the soak; returns the summary (``summary["ok"]`` says whether it passed)."""
    workdir = Path(tempfile.mkdtemp(prefix="mimic-soak-", dir=options.work_dir))
    try:
        summary = asyncio.run(_run(options, workdir))
    except BaseException:
        print(f"soak: the data folder and server log are kept in {workdir}")
        raise
    if options.keep or not summary["ok"]:
        summary["kept"] = str(workdir)
    else:
        shutil.rmtree(workdir, ignore_errors=True)
    return summary
