"""``python -m server.take_format bench [--frames N] [--repeat R]``: what reading and writing a long take costs.

Builds a take of N frames from the vector take's frames (every field filled, as a live take with a
custom set records it), then times parse_take (scan + schema + rules) and serialize_take, best of R.
Prints seconds and MB/s; compare versions by running both in one sitting (docs/benchmarks.md).
"""

from __future__ import annotations

import copy
import time
from typing import Any

from .validate import parse_take
from .vectors import vector_take
from .writer import serialize_take


def long_take(frames: int) -> dict[str, Any]:
    """The vector take stretched to ``frames`` frames at 30 fps, one live segment."""
    take = vector_take()
    pattern = take["frames"]
    step = 1000 / 30
    take["frames"] = [{**copy.deepcopy(pattern[i % len(pattern)]), "tMs": round(i * step, 3)} for i in range(frames)]
    take["durationMs"] = round(frames * step, 3)
    take["track"] = {**take["track"], "segments": [{"startMs": 0, "endMs": take["durationMs"], "label": take["track"]["labels"][0]}]}
    return take


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run(frames: int, repeat: int) -> dict[str, float]:
    text = serialize_take(long_take(frames))
    parsed = parse_take(text)
    mb = len(text.encode()) / 1e6
    read_s = _best(lambda: parse_take(text), repeat)
    write_s = _best(lambda: serialize_take(parsed), repeat)
    return {"frames": frames, "mb": mb, "parse_s": read_s, "serialize_s": write_s}


def main(frames: int, repeat: int) -> int:
    r = run(frames, repeat)
    print(f"take of {r['frames']} frames, {r['mb']:.1f} MB (best of {repeat})")
    print(f"  parse_take      {r['parse_s']:.3f} s  ({r['mb'] / r['parse_s']:.1f} MB/s)")
    print(f"  serialize_take  {r['serialize_s']:.3f} s  ({r['mb'] / r['serialize_s']:.1f} MB/s)")
    return 0
