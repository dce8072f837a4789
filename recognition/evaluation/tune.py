"""Compare training choices on analysed manifests: the evidence behind TrainConfig's defaults.

    python -m recognition.evaluation.tune MANIFEST.csv [MANIFEST.csv ...] [--blocks SETS] [--json OUT]
    python -m recognition.evaluation.tune MANIFEST.csv --confusion [--blocks SETS]

Each choice whose default TrainConfig justifies by a number (PCA for named schemas, its block
balance, its scaling, region selection) is varied one at a time from the defaults; every custom
subject of every manifest is trained with each variant and scored on its test rows exactly as
``npm run eval`` scores it (recognition.evaluation.run.score). The table has one row per variant
and, per manifest and feature set, the macro interval F1 on the test rows and the cross-validated
interval F1 of the training (what the HMM fit maximises).

``--confusion`` prints each subject's coaching confusion instead (trainedWith.cvConfusion, what the
app's coaching panel shows), for the default config.

Choose on data that no test gate scores: the e2e eval gate scores the astronaut performer, so a
default may change only for what another performer (or another seed) shows. The analyses come from
``npm run eval -- MANIFEST --blocks SETS`` (cached in .cache/eval; this command finds them there
through scripts/lib/evalCache.mjs and never runs the browser itself), or from ``--analyses DIR``.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path

from recognition.classify.train import TrainConfig

from . import run
from .manifest import ManifestError, parse_manifest
from .report import build_report

ROOT = Path(__file__).resolve().parents[2]

#: The feature sets compared by default: the app's three presets and the appearance blocks.
DEFAULT_SETS = "handcrafted,hog+lbp,eq5+mesh+blendshapes+hog+lbp,cnn,handcrafted+cnn"


@dataclass(frozen=True)
class Variant:
    name: str
    config: TrainConfig
    why: str


def variants(base: TrainConfig = TrainConfig()) -> list[Variant]:
    """The defaults, then each justified choice flipped alone."""
    return [
        Variant("defaults", base, "TrainConfig() as shipped"),
        Variant("no PCA (named schemas)", replace(base, pca_min_features=10**9, pca_min_features_plain=10**9),
                "pca_min_features: SVMs on the standardised (selected) features"),
        Variant("PCA not block-balanced", replace(base, pca_block_balance=False), "pca_block_balance=False"),
        Variant("pca_scale unit", replace(base, pca_scale="unit"), "projection scaled to unit variance on average"),
        Variant("pca_scale whiten", replace(base, pca_scale="whiten"), "each component unit variance"),
        Variant("no region selection", replace(base, select_regions=False), "select_regions=False (hog/lbp sets only)"),
    ]


_RESOLVE_JS = """
import { cachedPath } from './scripts/lib/evalCache.mjs';
let text = '';
for await (const chunk of process.stdin) text += chunk;
const plan = JSON.parse(text);
console.log(JSON.stringify(plan.map((e) => cachedPath(e.path, { features: e.features, cnn: e.cnn, canonical: e.canonical }))));
"""


def link_cached_analyses(manifest_path: Path, plan: run.AnalysisPlan, into: Path, blocks_arg: str) -> None:
    """Symlink every analysis the plan names from npm run eval's cache into ``into``."""
    entries = [p.as_json() for p in plan.analyses]
    r = subprocess.run(["node", "--input-type=module", "-e", _RESOLVE_JS], input=json.dumps(entries),
                       cwd=ROOT, capture_output=True, text=True)
    if r.returncode != 0:
        raise run.EvalError(f"could not locate the cached analyses (node scripts/lib/evalCache.mjs): {r.stderr.strip()}")
    missing = []
    for e, cached in zip(entries, json.loads(r.stdout)):
        if not Path(cached).exists():
            missing.append(e["path"])
            continue
        (into / e["analysis"]).symlink_to(cached)
    if missing:
        raise run.EvalError(f"{len(missing)} analyses are not cached (e.g. {missing[0]}): run "
                            f"npm run eval -- {manifest_path} --blocks {blocks_arg} first")


class _Reader:
    """Reads each analysis once per feature set (a hog + lbp analysis is hundreds of MB of JSON)."""

    def __init__(self, folder: Path, plan: run.AnalysisPlan, blocks: tuple[str, ...]) -> None:
        self.folder, self.plan, self.blocks, self.seen = folder, plan, blocks, {}

    def __call__(self, media: Path) -> run.Analysis:
        key = media.resolve()
        if key not in self.seen:
            self.seen[key] = run.load_analysis(self.folder / self.plan.features_from[key], self.blocks)
        return self.seen[key]


def score_custom(manifest_path: Path, read: _Reader, config: TrainConfig):
    """(report, each subject's trainedWith): run.score's path for custom subjects, with one training
    per subject serving both the test rows and the cross-validated numbers."""
    manifest = parse_manifest(manifest_path)
    results, trained = [], []
    for subject in manifest.subjects:
        if run.subject_kind(subject) != "custom":
            raise run.EvalError(f"subject {subject.name} has no custom train rows: tune compares custom training only")
        result, model = run.score_custom_subject(subject, read, read.blocks, config)
        results.append(result)
        trained.append({"subject": subject.name, "labels": list(model.labels), **model.trained_with})
    return build_report(results, manifest), trained


def _f(x) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.2f}"


def format_confusion(entry: dict, title: str) -> str:
    """A subject's coaching confusion (rows truth, columns predicted) with each label's recall."""
    labels = entry["labels"]
    width = max(len(s) for s in labels)
    lines = [f"{title}: subject {entry['subject']}, CV interval F1 {_f(entry['cvScore'])} (rows truth, columns predicted)",
             " " * (width + 2) + " ".join(f"{s[:7]:>7}" for s in labels) + "   recall"]
    for s, row in zip(labels, entry["cvConfusion"]):
        lines.append(f"{s:<{width}}  " + " ".join(f"{v:>7d}" for v in row) + f"   {_f(entry['cvRecall'].get(s))}")
    return "\n".join(lines)


def format_table(manifests: list[Path], sets, chosen: list[Variant], table: dict) -> str:
    """One row per variant; per manifest and feature set "test F1 / CV F1"."""
    head = [f"{m.parent.name}:{n}" for m in manifests for n, _ in sets]
    widths = [max(len(h), 11) for h in head]
    width = max(len("variant"), *(len(v.name) for v in chosen))
    lines = ["macro interval F1 on the test rows / cross-validated interval F1 of the training (mean over subjects)",
             f"{'variant':<{width}}  " + "  ".join(f"{h:>{w}}" for h, w in zip(head, widths))]
    for v in chosen:
        cells = [table[(v.name, i, n)] for i in range(len(manifests)) for n, _ in sets]
        lines.append(f"{v.name:<{width}}  " + "  ".join(f"{_f(c['testF1']) + ' / ' + _f(c['cvF1']):>{w}}"
                                                        for c, w in zip(cells, widths)))
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m recognition.evaluation.tune", description=__doc__.split("\n\n")[0])
    ap.add_argument("manifests", type=Path, nargs="+")
    ap.add_argument("--blocks", default=DEFAULT_SETS, help=f"feature sets, comma-separated (default {DEFAULT_SETS})")
    ap.add_argument("--confusion", action="store_true", help="print each subject's coaching confusion (default config) instead")
    ap.add_argument("--only", default=None, help="comma-separated variant names (default: all)")
    ap.add_argument("--analyses", type=Path, default=None,
                    help="a folder of analyses named as `run plan` names them, instead of npm run eval's cache "
                         "(whose keys change with every build of the web app)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    try:
        sets = run.parse_feature_sets(args.blocks)
        chosen = variants()
        if args.only:
            names = [s.strip() for s in args.only.split(",")]
            unknown = [n for n in names if n not in {v.name for v in chosen}]
            if unknown:
                raise run.EvalError(f"--only: unknown {unknown}; variants are {', '.join(v.name for v in chosen)}")
            chosen = [v for v in chosen if v.name in names]
        if args.confusion:
            chosen = [v for v in chosen if v.name == "defaults"] or [variants()[0]]
        table: dict[tuple[str, int, str], dict] = {}
        with tempfile.TemporaryDirectory(prefix="mimic-tune-") as tmp:
            for i, m in enumerate(args.manifests):
                plan = run.plan_analyses(parse_manifest(m), [b for _, b in sets], [run.BUILT_IN[run.DEFAULT_NETWORK]])
                folder = args.analyses or Path(tmp) / str(i)
                if args.analyses is None:
                    folder.mkdir()
                    link_cached_analyses(m, plan, folder, args.blocks)
                # Feature set by feature set, so one set's analyses at most are held in memory.
                for name, blocks in sets:
                    read = _Reader(folder, plan, blocks)
                    for v in chosen:
                        report, trained = score_custom(m, read, v.config)
                        table[(v.name, i, name)] = {
                            "manifest": str(m), "featureSet": name, "testF1": report.overall.macro.f1,
                            "cvF1": sum(t["cvScore"] for t in trained) / len(trained),
                            "macro": report.overall.macro.as_dict(), "trainedWith": trained,
                        }
                        for t in trained if args.confusion else ():
                            print(format_confusion(t, f"{m.parent.name}/{m.name} [{name}]") + "\n", flush=True)
        if not args.confusion:
            print(format_table(args.manifests, sets, chosen, table))
        if args.json:
            why = {v.name: v.why for v in chosen}
            rows = [{"variant": k[0], "why": why[k[0]], **cell} for k, cell in table.items()]
            args.json.write_text(json.dumps({"featureSets": [n for n, _ in sets], "rows": rows}, indent=1) + "\n")
            print(f"wrote {args.json}")
        return 0
    except ManifestError as exc:
        print(f"the manifest has problems:\n{exc}", file=sys.stderr)
        return 2
    except run.EvalError as exc:
        print(f"tune: {exc}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
