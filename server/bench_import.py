"""``python -m server.bench_import [--mb 300] [--whole]``: what a large take import costs the running server.

Writes a take file of about ``--mb`` megabytes into a temporary folder (frame by frame, so this
process stays small), starts the server on a free port in this process (uvicorn in a thread, a
temporary data folder), imports the file over HTTP, and meanwhile

* samples this process's resident memory every 20 ms (peak growth over the idle server's), and
* asks ``GET /api/health`` every 100 ms (how long the server takes to answer while it imports).

It checks the import (201, the frame count) and prints the numbers. ``--set`` imports an
expression-set export of that size instead (recordings of 45 frames with landmarks, ~1.3 MB each,
POST /api/sets/import). ``--junk`` imports that many
megabytes of random bytes instead (refused with 422; what matters is the memory). ``--whole`` also measures, in
the same process afterwards, what reading that file the pre-streaming way costs (the whole text,
``parse_take`` and the canonical lines in memory at once), for comparison.
Numbers depend on the machine: compare runs from one sitting (docs/benchmarks.md).
"""

from __future__ import annotations

import argparse
import http.client
import json
import os
import socket
import statistics
import tempfile
import threading
import time
from pathlib import Path

from server.take_format import TAKE_KEYS, js_number, to_json, vector_take

FRAME_MS = 1000 / 30


def rss_bytes() -> int:
    """This process's resident set size (Linux /proc; 0 elsewhere)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def write_take_file(path: Path, target_bytes: int) -> int:
    """A valid take of about ``target_bytes`` (the vector take's frames repeated at 30 fps); returns its frame count."""
    take = vector_take()
    pattern = []
    for frame in take["frames"]:
        text = to_json({**frame, "tMs": 0})
        assert text.startswith('{"tMs":0,')
        pattern.append(text[len('{"tMs":0') :])  # the frame after its time
    per_frame = sum(len(p) for p in pattern) / len(pattern) + 12
    frames = max(2, int(target_bytes / per_frame))
    duration = round(frames * FRAME_MS, 3)
    take["durationMs"] = duration
    take["track"] = {**take["track"], "segments": [{"startMs": 0, "endMs": duration, "label": take["track"]["labels"][0]}]}
    with open(path, "w", encoding="utf-8") as f:
        f.write("{")
        for n, key in enumerate(TAKE_KEYS):
            f.write(("" if n == 0 else ",\n") + json.dumps(key) + ":")
            if key != "frames":
                f.write(to_json(take[key]))
                continue
            f.write("[")
            for i in range(frames):
                f.write(("" if i == 0 else ",\n") + '{"tMs":' + js_number(round(i * FRAME_MS, 3)) + pattern[i % len(pattern)])
            f.write("]")
        f.write("}\n")
    return frames


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _Sampler(threading.Thread):
    def __init__(self, every_s: float) -> None:
        super().__init__(daemon=True)
        self.every_s, self.peak, self.stop = every_s, 0, threading.Event()

    def run(self) -> None:
        while not self.stop.is_set():
            self.peak = max(self.peak, rss_bytes())
            time.sleep(self.every_s)


class _HealthPoller(threading.Thread):
    def __init__(self, port: int, every_s: float) -> None:
        super().__init__(daemon=True)
        self.port, self.every_s, self.stop = port, every_s, threading.Event()
        self.latencies: list[float] = []
        self.statuses: set[int] = set()

    def run(self) -> None:
        while not self.stop.is_set():
            t0 = time.perf_counter()
            conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
            conn.request("GET", "/api/health")
            response = conn.getresponse()
            response.read()
            conn.close()
            self.latencies.append(time.perf_counter() - t0)
            self.statuses.add(response.status)
            self.stop.wait(self.every_s)


def _import(port: int, cookie: str, path: Path, url: str = "/api/takes/import") -> tuple[int, dict]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=3600)
    with open(path, "rb") as body:
        conn.request("POST", url, body=body, headers={
            "Content-Type": "application/json", "Content-Length": str(path.stat().st_size), "Cookie": cookie,
        })  # fmt: skip
        response = conn.getresponse()
        data = response.read()
    conn.close()
    return response.status, json.loads(data)


def _whole_file_cost(path: Path) -> tuple[float, int]:
    """Seconds and peak RSS growth of reading the file the pre-streaming way (all of it at once)."""
    from server.take_format import parse_take

    sampler = _Sampler(0.02)
    base = rss_bytes()
    sampler.start()
    t0 = time.perf_counter()
    take = parse_take(path.read_bytes().decode("utf-8"))
    lines = [to_json(f) for f in take["frames"]]
    seconds = time.perf_counter() - t0
    sampler.stop.set()
    sampler.join()
    del take, lines
    return seconds, sampler.peak - base


def write_junk_file(path: Path, target_bytes: int) -> None:
    """Random bytes: not UTF-8, not JSON, not a take."""
    with open(path, "wb") as f:
        for _ in range(0, target_bytes, 1 << 20):
            f.write(os.urandom(1 << 20))


def write_set_file(path: Path, target_bytes: int) -> int:
    """An expression-set export (neutral + wink, no model) of about ``target_bytes``; returns its recording count."""
    import random

    from recognition.features.schema import FEATURE_SCHEMA_VERSION, block_size

    blocks = ["eq5", "mesh", "blendshapes"]
    rng = random.Random(0)

    def recording(k: int) -> str:
        frames = [
            {
                "timestampMs": round(i * FRAME_MS, 3),
                "features": {b: [rng.gauss(k % 2 * 2, 0.3) for _ in range(block_size(b))] for b in blocks},
                "landmarks": [[rng.random(), rng.random(), rng.random() * 0.1] for _ in range(478)],
            }
            for i in range(45)
        ]
        return json.dumps({"featureSchemaVersion": FEATURE_SCHEMA_VERSION, "frames": frames})

    sample = len(recording(0))
    count = max(2, round(target_bytes / sample))
    with open(path, "w", encoding="utf-8") as f:
        head = {"format": "mimic.expression-set", "version": 1, "set": {"name": "bench", "featureBlocks": blocks, "featureSchemaVersion": FEATURE_SCHEMA_VERSION}}
        f.write(json.dumps(head)[:-1] + ',"expressions":[')
        for e, name in enumerate(("neutral", "wink")):
            mine = range(e, count, 2)
            f.write(("," if e else "") + json.dumps({"name": name, "isNeutral": name == "neutral"})[:-1] + ',"recordings":[')
            f.write(",".join(recording(k) for k in mine))
            f.write("]}")
        f.write('],"model":null}')
    return count


def run(mb: float, whole: bool, junk: bool = False, kind: str = "take") -> int:
    import uvicorn

    from server.app import create_app
    from server.settings import Settings

    with tempfile.TemporaryDirectory(prefix="mimic-bench-import-") as tmp:
        folder = Path(tmp)
        take_path = folder / "long.mimic-take.json"
        t0 = time.perf_counter()
        url = "/api/sets/import" if kind == "set" else "/api/takes/import"
        if junk:
            write_junk_file(take_path, int(mb * 1e6))
            frames = None
            print(f"junk file: {take_path.stat().st_size / 1e6:.1f} MB of random bytes")
        elif kind == "set":
            frames = write_set_file(take_path, int(mb * 1e6))
            print(f"set file: {frames} recordings, {take_path.stat().st_size / 1e6:.1f} MB (written in {time.perf_counter() - t0:.1f} s)")
        else:
            frames = write_take_file(take_path, int(mb * 1e6))
            print(f"take file: {frames} frames, {take_path.stat().st_size / 1e6:.1f} MB (written in {time.perf_counter() - t0:.1f} s)")
        size = take_path.stat().st_size

        port = _free_port()
        settings = Settings(data_dir=folder / "data", web_dist=folder / "no-web", port=port, max_import_bytes=max(size + 1024, 512 * 1024**2), log_level="WARNING")  # fmt: skip
        app = create_app(settings)
        access = app.state.access
        cookie = f"{access.cookie_name}={access.secret}"
        server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=port, log_config=None, access_log=False, lifespan="on"))
        thread = threading.Thread(target=server.run, daemon=True)
        thread.start()
        while not server.started:
            time.sleep(0.05)
        try:
            # Warm up (imports, first allocations) with a small file, then measure from an idle server.
            small = folder / "small.json"
            if kind == "set":
                write_set_file(small, 1_000_000)
            else:
                write_take_file(small, 200_000)
            status, _ = _import(port, cookie, small, url)
            assert status == 201, status
            idle = rss_bytes()

            sampler, poller = _Sampler(0.02), _HealthPoller(port, 0.1)
            sampler.start()
            poller.start()
            t0 = time.perf_counter()
            status, answer = _import(port, cookie, take_path, url)
            seconds = time.perf_counter() - t0
            poller.stop.set()
            sampler.stop.set()
            poller.join()
            sampler.join()
            time.sleep(0.5)
            after = rss_bytes()
        finally:
            server.should_exit = True
            thread.join(timeout=30)

        lat = sorted(poller.latencies)
        if junk:
            ok = status == 422
            print(f"import: HTTP {status} {answer.get('detail')!r}, {seconds:.1f} s")
        elif kind == "set":
            stored = sum(e["recordingCount"] for e in answer.get("expressions", []))
            ok = status == 201 and stored == frames
            print(f"import: HTTP {status}, {stored} recordings stored, {seconds:.1f} s ({size / 1e6 / seconds:.1f} MB/s)")
        else:
            ok = status == 201 and answer.get("frameCount") == frames
            print(f"import: HTTP {status}, {answer.get('frameCount', answer)} frames stored, {seconds:.1f} s ({size / 1e6 / seconds:.1f} MB/s)")
        print(f"server RSS: idle {idle / 1e6:.0f} MB, peak {sampler.peak / 1e6:.0f} MB (+{(sampler.peak - idle) / 1e6:.0f} MB), "
              f"after {after / 1e6:.0f} MB (+{(after - idle) / 1e6:.0f} MB)")  # fmt: skip
        if lat:
            print(f"/api/health during the import: {len(lat)} answers {sorted(poller.statuses)}, "
                  f"median {statistics.median(lat) * 1000:.0f} ms, max {lat[-1] * 1000:.0f} ms")  # fmt: skip
        if whole and not junk and kind == "take":
            seconds, growth = _whole_file_cost(take_path)
            print(f"whole-file way (parse_take + lines in memory, no server): {seconds:.1f} s, peak RSS +{growth / 1e6:.0f} MB")
        return 0 if ok else 1


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m server.bench_import", description=__doc__.split("\n\n")[0])
    parser.add_argument("--mb", type=float, default=300.0, help="size of the take file to import (default 300)")
    parser.add_argument("--whole", action="store_true", help="also measure reading the file whole, the pre-streaming way")
    parser.add_argument("--set", action="store_true", help="import an expression-set export of --mb megabytes instead")
    parser.add_argument("--junk", action="store_true", help="import --mb megabytes of random bytes instead of a take")
    args = parser.parse_args(argv)
    return run(args.mb, args.whole, args.junk, "set" if args.set else "take")


if __name__ == "__main__":
    raise SystemExit(main())
