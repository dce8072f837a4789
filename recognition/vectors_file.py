"""Writing and checking a shared test-vector file (tests/vectors/*.json), for the generators that
lay a document out one line per top-level field and per case (readable diffs)."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any


def render(doc: dict[str, Any]) -> str:
    """Fixed layout: one line per top-level field and per case, for readable diffs."""
    lines = ["{"]
    keys = list(doc)
    for i, k in enumerate(keys):
        sep = "," if i < len(keys) - 1 else ""
        v = doc[k]
        if isinstance(v, list) and v and isinstance(v[0], dict):
            lines.append(f"{json.dumps(k)}:[")
            lines += [json.dumps(c, separators=(",", ":")) + ("," if j < len(v) - 1 else "") for j, c in enumerate(v)]
            lines.append(f"]{sep}")
        else:
            lines.append(f"{json.dumps(k)}:{json.dumps(v, separators=(',', ':'))}{sep}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def vectors_main(argv: list[str] | None, *, generator: str, output: Path, build: Callable[[], dict[str, Any]], description: str) -> int:
    """The generator's command line: write the file, or with --check compare (exit 1 when it differs)."""
    ap = argparse.ArgumentParser(prog=generator, description=description)
    ap.add_argument("--check", action="store_true", help="only compare with the committed file")
    args = ap.parse_args(argv)
    text = render(build())
    if args.check:
        if not output.exists() or output.read_text() != text:
            print(f"{output} differs from a regeneration: run {generator}", file=sys.stderr)
            return 1
        print(f"{output} is up to date")
        return 0
    output.write_text(text)
    print(output)
    return 0
