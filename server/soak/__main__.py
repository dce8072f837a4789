"""``python -m server.soak [--seconds 60] [--clients 16] [--kills N] [--seed S] [--json PATH]``

Prints the report (docs/soak.md explains it); exits 0 when nothing acknowledged was lost, the
database passed integrity_check, every kill was survived and no answer was unexpected, else 1
(2 for bad options).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from server.soak.report import report
from server.soak.run import Options, SoakTimeout, run_soak
from server.soak.server_process import ServerFailed


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="python -m server.soak", description="Soak and fault test of the Mimic server (loopback only).")
    parser.add_argument("--seconds", type=float, default=60.0, help="how long the clients run (default 60)")
    parser.add_argument("--clients", type=int, default=16, help="concurrent studio sessions (default 16)")
    parser.add_argument("--kills", type=int, default=None, help="SIGKILLs of the server during the run (default one per 10 s)")
    parser.add_argument("--seed", type=int, default=1, help="seeds the kill moments and every client's choices (default 1)")
    parser.add_argument("--jobs", type=int, default=None, help="training jobs to see succeed, at most 2 at once (default one per 15 s)")
    parser.add_argument("--chunk-frames", type=int, default=30, help="frames per take append (default 30: one second)")
    parser.add_argument("--json", type=Path, default=None, help="also write the summary as JSON to this file")
    parser.add_argument("--timeout", type=float, default=None, help="give up (exit 1) if the whole run, checks included, takes longer")
    parser.add_argument("--keep", action="store_true", help="keep the data folder and server log (kept anyway on failure)")
    args = parser.parse_args(argv)
    if args.seconds <= 0 or args.clients < 1 or (args.kills is not None and args.kills < 0) or args.chunk_frames < 1:
        parser.error("--seconds, --clients and --chunk-frames must be positive, --kills at least 0")
    if args.jobs is not None and args.jobs < 0:
        parser.error("--jobs must be at least 0")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    options = Options(
        seconds=args.seconds, clients=args.clients, kills=args.kills, seed=args.seed, jobs=args.jobs,
        chunk_frames=args.chunk_frames, keep=args.keep, deadline_s=args.timeout,
    )  # fmt: skip
    try:
        summary = run_soak(options)
    except (SoakTimeout, ServerFailed) as exc:
        print(f"soak: {exc}", file=sys.stderr)
        return 1
    print(report(summary), flush=True)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(summary, indent=2) + "\n")
    return 0 if summary["ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
