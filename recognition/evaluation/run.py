"""Back end of ``npm run eval`` (seed 000 [0076]-[0077]): train one set per subject from its
analysed train rows with the real training code, decode its test rows, and report.

The Node command (scripts/eval.mjs) first asks for the plan, runs the browser pipeline (headless
Chromium, ``npm run analyze --features``) on every media file the plan names, then calls ``score``:

    python -m recognition.evaluation.run plan MANIFEST.csv
    python -m recognition.evaluation.run score MANIFEST.csv --analyses DIR [--blocks eq5+mesh] [--json OUT]

Decoding uses the Python reference recogniser, which the browser's port matches value by value
(tests/vectors/classify.v1.json). An image is one frame, decided without temporal smoothing.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

from recognition.classify.ensemble import initial_ensemble_state, score_ensembles
from recognition.classify.hmm import decode_label, emission_probabilities
from recognition.classify.recognizer import initial_recognizer_state, recognize_step
from recognition.classify.train import LabelledRecording, TrainConfig, train_expression_model
from recognition.features.schema import BLOCK_NAMES, FEATURE_SCHEMA_VERSION

from .labels import NEUTRAL
from .manifest import ManifestError, ManifestRow, Subject, parse_manifest
from .report import FrameLabels, build_report, evaluate_subject, format_report, report_to_json

DEFAULT_BLOCKS = ("eq5", "mesh", "blendshapes")


class EvalError(RuntimeError):
    """A problem the user can act on (printed without a traceback)."""


def analysis_name(path: Path) -> str:
    """File name of one media file's analysis, stable for its resolved path."""
    return hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:16] + ".jsonl"


def media_files(rows: list[ManifestRow]) -> list[Path]:
    """Every distinct media file the manifest uses, in first-use order."""
    seen: dict[Path, None] = {}
    for r in rows:
        seen.setdefault(r.path.resolve(), None)
    return list(seen)


def load_analysis(path: Path, blocks: tuple[str, ...]) -> tuple[np.ndarray, list[np.ndarray | None], float]:
    """Timestamps (s), feature vectors (None where no face), and the duration (s) of one analysis."""
    if not path.exists():
        raise EvalError(f"analysis {path} is missing: run the eval command, not this module alone")
    times, feats = [], []
    for line in path.read_text().splitlines():
        rec = json.loads(line)
        times.append(rec["timestampMs"] / 1000)
        f = rec.get("features")
        if f is None:
            raise EvalError(f"{path} has no features: analyse with --features")
        if "error" in f:
            feats.append(None)
            continue
        missing = [b for b in blocks if b not in f]
        if missing:
            raise EvalError(f"{path} lacks feature blocks {missing}: analyse with --features all")
        feats.append(np.concatenate([np.asarray(f[b], dtype=np.float64) for b in blocks]))
    t = np.asarray(times)
    step = float(np.median(np.diff(t))) if len(t) > 1 else 1 / 30
    return t, feats, float(t[-1] + step) if len(t) else 0.0


def _row_frames(row: ManifestRow, t: np.ndarray, feats: list[np.ndarray | None]) -> list[np.ndarray]:
    if row.whole_file:
        idx = range(len(t))
    else:
        idx = np.nonzero((t >= row.start_s) & (t < row.end_s))[0]
    return [feats[i] for i in idx if feats[i] is not None]


def train_subject(subject: Subject, analyses: Path, blocks: tuple[str, ...], config: TrainConfig):
    """Train the subject's set from its train rows."""
    recordings = []
    for row in subject.train:
        t, feats, _ = load_analysis(analyses / analysis_name(row.path), blocks)
        frames = _row_frames(row, t, feats)
        if not frames:
            raise EvalError(f"manifest row {row.row}: no face found in {row.path_text} between {row.start_s} and {row.end_s} s")
        recordings.append(LabelledRecording(np.stack(frames), [row.label] * len(frames)))
    if NEUTRAL not in {r.label for r in subject.train}:
        raise EvalError(f"subject {subject.name}: add a train row labelled neutral (the resting face)")
    schema = f"v{FEATURE_SCHEMA_VERSION}:" + "+".join(blocks)
    try:
        return train_expression_model(recordings, feature_schema=schema, config=config)
    except ValueError as exc:
        raise EvalError(f"subject {subject.name}: {exc}") from exc


def decode_video(model, t: np.ndarray, feats: list[np.ndarray | None]) -> list[str | None]:
    """Online decoding, frame by frame, exactly as the browser does it; no face = None, state kept."""
    state = initial_recognizer_state(model)
    labels: list[str | None] = []
    for x in feats:
        if x is None:
            labels.append(None)
            continue
        state, out = recognize_step(model, state, x)
        labels.append(out.label)
    return labels


def decide_image(model, x: np.ndarray | None) -> str | None:
    """One frame without temporal smoothing: softmax of the trained ensembles, then the threshold."""
    if x is None:
        return None
    scores, _ = score_ensembles(model, initial_ensemble_state(model), x)
    posterior = emission_probabilities(scores, model.hmm.temperature)
    return model.labels[decode_label(posterior, model.hmm.thresholds)]


def score(manifest_path: Path, analyses: Path, blocks: tuple[str, ...], config: TrainConfig = TrainConfig()):
    manifest = parse_manifest(manifest_path)
    results = []
    for subject in manifest.subjects:
        if subject.uses_canonical:
            raise EvalError(
                f"subject {subject.name} has no train rows: it would be scored by the canonical recogniser, "
                "which is not available yet (issue 4); add train rows for it"
            )
        model = train_subject(subject, analyses, blocks, config)
        videos, images = {}, {}
        for test in subject.test_videos:
            t, feats, end_s = load_analysis(analyses / analysis_name(test.path), blocks)
            videos[test.path] = FrameLabels(list(t), decode_video(model, t, feats), end_s)
        for test in subject.test_images:
            _, feats, _ = load_analysis(analyses / analysis_name(test.path), blocks)
            images[test.path] = decide_image(model, feats[0] if feats else None)
        results.append(evaluate_subject(subject, videos, images))
    return build_report(results, manifest)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m recognition.evaluation.run", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p_plan = sub.add_parser("plan", help="list the media files to analyse, as JSON")
    p_plan.add_argument("manifest", type=Path)
    p_score = sub.add_parser("score", help="train, decode and report")
    p_score.add_argument("manifest", type=Path)
    p_score.add_argument("--analyses", type=Path, required=True)
    p_score.add_argument("--blocks", default="+".join(DEFAULT_BLOCKS), help="feature blocks joined by + (eq5, mesh, blendshapes, hog, lbp)")
    p_score.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    try:
        if args.cmd == "plan":
            manifest = parse_manifest(args.manifest)
            files = media_files(list(manifest.rows))
            json.dump([{"path": str(p), "analysis": analysis_name(p)} for p in files], sys.stdout)
            sys.stdout.write("\n")
            return 0
        blocks = tuple(b for b in args.blocks.split("+") if b)
        unknown = [b for b in blocks if b not in BLOCK_NAMES]
        if unknown or not blocks:
            raise EvalError(f"--blocks: unknown {unknown}; choose from {'+'.join(BLOCK_NAMES)}")
        report = score(args.manifest, args.analyses, blocks)
        print(f"features: {'+'.join(blocks)}")
        print(format_report(report))
        if args.json:
            args.json.write_text(json.dumps(report_to_json(report), indent=1) + "\n")
            print(f"wrote {args.json}")
        return 0
    except ManifestError as exc:
        print(f"the manifest has problems:\n{exc}", file=sys.stderr)
        return 2
    except EvalError as exc:
        print(f"eval: {exc}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
