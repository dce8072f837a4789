"""Back end of ``npm run eval`` (seed 000 [0076]-[0077]): train one set per subject from its
analysed train rows with the real training code, decode its test rows, and report.

The Node command (scripts/eval.mjs) first asks for the plan, runs the browser pipeline (headless
Chromium, ``npm run analyze --features``) on every media file the plan names, then calls ``score``:

    python -m recognition.evaluation.run plan MANIFEST.csv
    python -m recognition.evaluation.run score MANIFEST.csv --analyses DIR [--blocks eq5+mesh] [--json OUT]
    python -m recognition.evaluation.run score MANIFEST.csv --analyses DIR --compare   # one row per feature set

``--blocks`` takes one feature set or a comma list of them (blocks joined by +, or the names
handcrafted, cnn, handcrafted+cnn); several sets are scored on the same analyses and printed as one
table with a row per set (``--compare`` is the three named sets).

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
#: The feature sets a custom set can be created with (web/src/ui/ExpressionsPanel.tsx FEATURE_PRESETS).
FEATURE_SETS: dict[str, tuple[str, ...]] = {
    "handcrafted": DEFAULT_BLOCKS,
    "cnn": ("cnn",),
    "handcrafted+cnn": DEFAULT_BLOCKS + ("cnn",),
}
COMPARE = ("handcrafted", "cnn", "handcrafted+cnn")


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
            how = "--features all --cnn" if "cnn" in missing else "--features all"
            raise EvalError(f"{path} lacks feature blocks {missing}: analyse with {how}")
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


def parse_feature_sets(text: str) -> list[tuple[str, tuple[str, ...]]]:
    """'handcrafted,eq5+cnn' -> [(name, blocks), ...]; blocks in schema order. EvalError names what is wrong."""
    out = []
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        blocks = FEATURE_SETS.get(item) or tuple(b for b in item.split("+") if b)
        unknown = [b for b in blocks if b not in BLOCK_NAMES]
        if unknown or not blocks:
            raise EvalError(f"--blocks: unknown {unknown or item!r}; use blocks from {'+'.join(BLOCK_NAMES)} "
                            f"or the feature sets {', '.join(FEATURE_SETS)}, comma-separated")
        out.append((item, tuple(b for b in BLOCK_NAMES if b in blocks)))
    if not out:
        raise EvalError("--blocks is empty")
    return out


def format_comparison(rows: list[tuple[str, tuple[str, ...], object]]) -> str:
    """One line per feature set: macro P/R/F1/C-Ratio over intervals, pooled F1, image accuracy."""
    def f(x):
        return "-" if x is None else f"{x:.2f}"

    width = max(len("feature set"), *(len(n) for n, _, _ in rows))
    lines = [f"{'feature set':<{width}}  {'dims':>5}  {'P':>5} {'R':>5} {'F1':>5} {'C-Ratio':>7}  {'pooled F1':>9}  {'img acc':>7}"]
    from recognition.features.schema import block_size

    for name, blocks, report in rows:
        o = report.overall
        m = o.macro
        pf1 = o.pooled.scores().f1 if o.n_videos else None
        lines.append(f"{name:<{width}}  {sum(block_size(b) for b in blocks):>5}  {f(m.precision):>5} {f(m.recall):>5} "
                     f"{f(m.f1):>5} {f(m.c_ratio):>7}  {f(pf1):>9}  {f(o.accuracy):>7}")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m recognition.evaluation.run", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p_plan = sub.add_parser("plan", help="list the media files to analyse, as JSON")
    p_plan.add_argument("manifest", type=Path)
    p_score = sub.add_parser("score", help="train, decode and report")
    p_score.add_argument("manifest", type=Path)
    p_score.add_argument("--analyses", type=Path, required=True)
    p_score.add_argument("--blocks", default="+".join(DEFAULT_BLOCKS),
                         help="feature set(s), comma-separated: blocks joined by + (eq5, mesh, blendshapes, hog, lbp, cnn) "
                              "or handcrafted, cnn, handcrafted+cnn")
    p_score.add_argument("--compare", action="store_true", help="score handcrafted, cnn and handcrafted+cnn: one row each")
    p_score.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    try:
        if args.cmd == "plan":
            manifest = parse_manifest(args.manifest)
            files = media_files(list(manifest.rows))
            json.dump([{"path": str(p), "analysis": analysis_name(p)} for p in files], sys.stdout)
            sys.stdout.write("\n")
            return 0
        sets = parse_feature_sets(",".join(COMPARE) if args.compare else args.blocks)
        if len(sets) == 1:
            (_, blocks), = sets
            report = score(args.manifest, args.analyses, blocks)
            print(f"features: {'+'.join(blocks)}")
            print(format_report(report))
            doc = report_to_json(report)
        else:
            rows = [(name, blocks, score(args.manifest, args.analyses, blocks)) for name, blocks in sets]
            print(f"feature sets on the same analyses ({args.manifest.name}; interval scores at IoU >= {rows[0][2].min_iou:g}):")
            print(format_comparison(rows))
            doc = {"featureSets": [{"name": n, "blocks": list(b), "report": report_to_json(r)} for n, b, r in rows]}
        if args.json:
            args.json.write_text(json.dumps(doc, indent=1) + "\n")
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
