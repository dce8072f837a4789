"""Train the benchmark's custom-expression models from a generated training take (for `npm run bench`).

    .venv/bin/python scripts/lib/bench_model.py --analysis A.jsonl --ground-truth train.csv \
        --model eq5+mesh+blendshapes=OUT1.json [--model eq5+mesh+blendshapes+hog+lbp=OUT2.json ...]

The analysis is the browser pipeline's per-frame output with features (what `npm run eval` caches
in .cache/eval/). The training segments are the eval's (training.fixtures.eval_manifest: 1.5 s of
neutral, then 1.5 s of each expression's performance in the training take), and training goes
only through the public API (train_expression_model → model_to_json), so a model-format change
reaches the bench. The analysis is read once for all requested models.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from recognition.classify.model import model_to_json  # noqa: E402
from recognition.classify.train import LabelledRecording, train_expression_model  # noqa: E402
from recognition.features.schema import FEATURE_SCHEMA_VERSION  # noqa: E402
from training.fixtures.eval_manifest import read_truth, train_rows  # noqa: E402


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--analysis", type=Path, required=True)
    ap.add_argument("--ground-truth", type=Path, required=True)
    ap.add_argument("--model", action="append", required=True, help="BLOCKS=OUT.json (blocks joined by +)")
    args = ap.parse_args(argv)
    specs = []
    for m in args.model:
        blocks, _, out = m.partition("=")
        if not blocks or not out:
            ap.error(f"--model {m}: expected BLOCKS=OUT.json")
        specs.append((tuple(b for b in blocks.split("+") if b), Path(out)))

    rows = train_rows(read_truth(args.ground_truth), args.analysis.name, "bench")
    segments = [(label, float(s), float(e)) for _, label, _, _, s, e in rows]
    needed = sorted({b for blocks, _ in specs for b in blocks})

    # Per segment: the frames (dict of needed blocks) whose timestamp falls inside it.
    frames: list[list[dict[str, list[float]]]] = [[] for _ in segments]
    t0 = time.perf_counter()
    with open(args.analysis) as f:
        for line in f:
            rec = json.loads(line)
            t = rec["timestampMs"] / 1000
            feats = rec.get("features")
            if feats is None:
                raise SystemExit(f"{args.analysis} has no features (analyse with --features all)")
            if "error" in feats:
                continue
            for i, (_, s, e) in enumerate(segments):
                if s <= t < e:
                    missing = [b for b in needed if b not in feats]
                    if missing:
                        raise SystemExit(f"{args.analysis} lacks feature blocks {missing} (analyse with --features all)")
                    frames[i].append({b: feats[b] for b in needed})
    load_s = time.perf_counter() - t0
    empty = [segments[i][0] for i, fr in enumerate(frames) if not fr]
    if empty:
        raise SystemExit(f"no face found in the training segments of {empty}")

    for blocks, out in specs:
        t1 = time.perf_counter()
        recordings = [
            LabelledRecording(np.array([np.concatenate([fr[b] for b in blocks]) for fr in seg], dtype=np.float64), [label] * len(seg))
            for (label, _, _), seg in zip(segments, frames)
        ]
        schema = f"v{FEATURE_SCHEMA_VERSION}:" + "+".join(blocks)
        model = train_expression_model(recordings, feature_schema=schema)
        doc = model_to_json(model)
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_suffix(out.suffix + ".partial")
        tmp.write_text(json.dumps(doc))
        tmp.replace(out)
        n = sum(len(e["svms"]) for e in doc["ensembles"].values())
        print(
            f"bench model {schema}: {len(doc['labels'])} labels, {doc.get('featureCount', '?')} features, {n} SVMs, "
            f"{sum(len(s) for s in frames)} training frames, trained in {time.perf_counter() - t1:.1f} s → {out}"
        )
    print(f"(analysis read in {load_s:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
