"""Back end of ``npm run eval`` (seed 000 [0076]-[0077]; DESIGN §7): score each subject of a manifest
with the recogniser the app would use for it, on analyses the browser pipeline wrote.

Three kinds of subject, told apart by their train rows:

- **custom** (train rows with any non-canonical label): a set trained from its train rows with the
  real training code, test rows decoded online as the browser does;
- **canonical** (no train rows): the canonical network the app uses (face-api by default), its
  probabilities HMM-smoothed as the canonical worker smooths them (recognition.canonical);
- **blended** (train rows labelled only with the seven canonical expressions, like "Teach Mimic
  your face" records them): a personal set trained from the train rows × the canonical network,
  the app's product of experts, at the weight ``--blend W`` or, without it, a W fitted by
  cross-validation on the train rows (recognition.evaluation.canonical).

The Node command (scripts/eval.mjs) asks for the plan, has the browser pipeline analyse every file
it names with the options it names (cached), links the analyses into one folder, then scores::

    python -m recognition.evaluation.run plan MANIFEST.csv [options]
    python -m recognition.evaluation.run score MANIFEST.csv --analyses DIR [options] [--json OUT]

Options (the same for both): ``--blocks`` one feature set or a comma list (blocks joined by +, or
handcrafted, cnn, handcrafted+cnn) for custom and blended sets, several printed as one table;
``--compare`` the three named sets; ``--canonical faceapi|fer|PATH.onnx`` the network;
``--compare-canonical`` one row per network (face-api, fer, and the PATH when --canonical names
one); ``--blend W`` the blended recogniser's weight.

Decoding uses the Python references, which the browser's ports match value by value
(tests/vectors/classify.v1.json, canonical_recogniser.v1.json). An image is one frame, decided
without temporal smoothing.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from recognition.canonical.blend import CANONICAL_PRIOR_WEIGHT
from recognition.canonical.labels import CANONICAL_LABELS
from recognition.classify.ensemble import initial_ensemble_state, score_ensembles
from recognition.classify.hmm import decode_label, emission_probabilities
from recognition.classify.decision import DecisionState, RecogniserAnswer, decide_expression
from recognition.classify.recognizer import initial_recognizer_state, recognize_step
from recognition.classify.train import LabelledRecording, TrainConfig, train_expression_model
from recognition.features.schema import BLOCK_NAMES, FEATURE_BLOCKS, FEATURE_SCHEMA_VERSION

from .canonical import (
    decide_blended_image,
    decide_canonical_image,
    decode_blended_video,
    decode_canonical_video,
    fit_blend_weight,
)
from .labels import NEUTRAL, is_canonical
from .manifest import Manifest, ManifestError, ManifestRow, Subject, parse_manifest
from .networks import BUILT_IN, COMPARED, DEFAULT_NETWORK, Network, NetworkError, resolve_network
from .report import FrameLabels, build_report, evaluate_subject, format_report, report_to_json

DEFAULT_BLOCKS = ("eq5", "mesh", "blendshapes")
#: The feature sets a custom set can be created with (web/src/ui/ExpressionsPanel.tsx FEATURE_PRESETS).
FEATURE_SETS: dict[str, tuple[str, ...]] = {
    "handcrafted": DEFAULT_BLOCKS,
    "cnn": ("cnn",),
    "handcrafted+cnn": DEFAULT_BLOCKS + ("cnn",),
}
COMPARE = ("handcrafted", "cnn", "handcrafted+cnn")
_CROP_BLOCKS = frozenset(b.name for b in FEATURE_BLOCKS if b.kind == "crop")


class EvalError(RuntimeError):
    """A problem the user can act on (printed without a traceback)."""


# ---------------------------------------------------------------- subjects and the analysis plan


def subject_kind(subject: Subject) -> str:
    """'canonical' (no train rows), 'blended' (only canonical train labels) or 'custom'."""
    if subject.uses_canonical:
        return "canonical"
    return "blended" if all(is_canonical(r.label) for r in subject.train) else "custom"


def analysis_name(path: Path, network: str | None = None) -> str:
    """File name of one media file's analysis, stable for its resolved path (and the network's key)."""
    stem = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:16]
    return f"{stem}.{network}.jsonl" if network else f"{stem}.jsonl"


def media_files(rows: list[ManifestRow]) -> list[Path]:
    """Every distinct media file the manifest uses, in first-use order."""
    seen: dict[Path, None] = {}
    for r in rows:
        seen.setdefault(r.path.resolve(), None)
    return list(seen)


@dataclass(frozen=True)
class PlannedAnalysis:
    """One analysis the browser pipeline must write: a media file, the canonical network run on
    every frame (or none), and the feature blocks ('geometry' or 'all'; cnn = face-api's embedding
    too)."""

    media: Path
    network: Network | None
    features: str
    cnn: bool

    @property
    def name(self) -> str:
        return analysis_name(self.media, self.network.key if self.network else None)

    def as_json(self) -> dict:
        return {"path": str(self.media), "analysis": self.name, "features": self.features, "cnn": self.cnn,
                "canonical": self.network.plan() if self.network else None}


@dataclass(frozen=True)
class AnalysisPlan:
    """Every analysis of an evaluation, and for each media file the one that carries its features."""

    analyses: tuple[PlannedAnalysis, ...]
    features_from: dict[Path, str]

    def network_file(self, media: Path, network: Network) -> str:
        return analysis_name(media, network.key)


def plan_analyses(manifest: Manifest, block_sets: list[tuple[str, ...]], networks: list[Network]) -> AnalysisPlan:
    """What to analyse so every subject can be scored with every feature set and network: custom
    and blended subjects need feature blocks on all their files, canonical and blended ones the
    networks' probabilities (blended ones on the train files too, for the weight's fit)."""
    blocks_all = {b for s in block_sets for b in s}
    blocks: dict[Path, set[str]] = {}
    nets: dict[Path, list[Network]] = {}
    for subject in manifest.subjects:
        kind = subject_kind(subject)
        rows = list(subject.train) + list(subject.test)
        if kind == "blended" and "cnn" in blocks_all and any(n.key != "faceapi" for n in networks):
            raise EvalError(f"subject {subject.name} is blended with the network, and the cnn block is face-api's embedding: "
                            "batch mode runs one network per analysis, so score it with --canonical faceapi or blocks without cnn")
        for r in rows:
            m = r.path.resolve()
            blocks.setdefault(m, set())
            nets.setdefault(m, [])
            if kind in ("custom", "blended"):
                blocks[m] |= blocks_all
            if kind == "blended" or (kind == "canonical" and r.role == "test"):
                nets[m] += [n for n in networks if n not in nets[m]]
    out: list[PlannedAnalysis] = []
    features_from: dict[Path, str] = {}
    for m in media_files(list(manifest.rows)):
        need = blocks[m]
        # The geometric blocks cost next to nothing beside the landmarks, so every analysis has
        # them: a canonical-only analysis then serves a blended or custom subject of the same file.
        mode = "all" if need & _CROP_BLOCKS else "geometry"
        cnn = "cnn" in need
        planned = [PlannedAnalysis(m, n, mode, cnn and n.key == "faceapi") for n in nets[m]]
        if cnn and not any(p.cnn for p in planned):
            planned.append(PlannedAnalysis(m, BUILT_IN["faceapi"], mode, True))
        elif not planned:
            planned.append(PlannedAnalysis(m, None, mode, False))
        if need:
            features_from[m] = next(p for p in planned if p.cnn or not cnn).name
        out += planned
    return AnalysisPlan(tuple(out), features_from)


# ---------------------------------------------------------------- analyses


@dataclass(frozen=True)
class Analysis:
    """One analysis file read back: timestamps (s), feature vectors and canonical probabilities
    (None where there are none: no face, or not asked for), and the duration (s)."""

    times: np.ndarray
    features: list[np.ndarray | None]
    probabilities: list[np.ndarray | None]
    end_s: float


def load_analysis(path: Path, blocks: tuple[str, ...] | None, network: Network | None = None) -> Analysis:
    """Read an analysis; ``blocks`` None reads no features, ``network`` None no probabilities."""
    if not path.exists():
        raise EvalError(f"analysis {path} is missing: run the eval command (npm run eval), not this module alone")
    times, feats, probs = [], [], []
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        rec = json.loads(line)
        times.append(rec["timestampMs"] / 1000)
        feats.append(_features(path, rec, blocks) if blocks is not None else None)
        probs.append(_probabilities(path, n, rec, network) if network is not None else None)
    t = np.asarray(times)
    step = float(np.median(np.diff(t))) if len(t) > 1 else 1 / 30
    return Analysis(t, feats, probs, float(t[-1] + step) if len(t) else 0.0)


def _features(path: Path, rec: dict, blocks: tuple[str, ...]) -> np.ndarray | None:
    f = rec.get("features")
    if f is None:
        raise EvalError(f"{path} has no features: analyse with --features")
    if "error" in f:
        return None
    missing = [b for b in blocks if b not in f]
    if missing:
        how = "--features all --cnn" if "cnn" in missing else "--features all"
        raise EvalError(f"{path} lacks feature blocks {missing}: analyse with {how}")
    return np.concatenate([np.asarray(f[b], dtype=np.float64) for b in blocks])


def _probabilities(path: Path, line: int, rec: dict, network: Network) -> np.ndarray | None:
    if "canonical" not in rec:
        raise EvalError(f"{path} has no canonical probabilities: it was analysed without a canonical network; "
                        f"analyse it with {network.name} (npm run eval does)")
    c = rec["canonical"]
    if c is None:
        return None
    if c.get("network") != network.browser_id:
        raise EvalError(f"{path} line {line}: its probabilities come from {c.get('network')!r}, not {network.name}; "
                        "delete .cache/eval and evaluate again")
    if list(c.get("labels", [])) != list(CANONICAL_LABELS) or len(c.get("probabilities", [])) != len(CANONICAL_LABELS):
        raise EvalError(f"{path} line {line}: canonical probabilities must be {len(CANONICAL_LABELS)} values in the order "
                        f"{', '.join(CANONICAL_LABELS)}")
    return np.asarray(c["probabilities"], dtype=np.float64)


def _row_frames(row: ManifestRow, t: np.ndarray) -> np.ndarray:
    if row.whole_file:
        return np.arange(len(t))
    return np.nonzero((t >= row.start_s) & (t < row.end_s))[0]


def _train_recordings(subject: Subject, read) -> tuple[list[LabelledRecording], list[np.ndarray | None]]:
    """One recording per train row (its frames with features) and the same frames' probabilities."""
    recordings, probs = [], []
    for row in subject.train:
        a = read(row.path)
        idx = [i for i in _row_frames(row, a.times) if a.features[i] is not None]
        if not idx:
            raise EvalError(f"manifest row {row.row}: no face found in {row.path_text} between {row.start_s} and {row.end_s} s")
        recordings.append(LabelledRecording(np.stack([a.features[i] for i in idx]), [row.label] * len(idx)))
        probs += [a.probabilities[i] for i in idx]
    if NEUTRAL not in {r.label for r in subject.train}:
        raise EvalError(f"subject {subject.name}: add a train row labelled neutral (the resting face)")
    return recordings, probs


def _train(subject: Subject, recordings: list[LabelledRecording], blocks: tuple[str, ...], config: TrainConfig):
    schema = f"v{FEATURE_SCHEMA_VERSION}:" + "+".join(blocks)
    try:
        return train_expression_model(recordings, feature_schema=schema, config=config)
    except ValueError as exc:
        raise EvalError(f"subject {subject.name}: {exc}") from exc


def decode_video(model, t: np.ndarray, feats: list[np.ndarray | None]) -> list[str | None]:
    """Online decoding, frame by frame, exactly as the browser does it: the set recognises, the
    expression decision (recognition.classify.decision) gives the label; no face = None, state kept."""
    state = initial_recognizer_state(model)
    decision = DecisionState()
    labels: list[str | None] = []
    for x in feats:
        if x is None:
            labels.append(None)
            continue
        state, out = recognize_step(model, state, x)
        decision, e = decide_expression(decision, True, RecogniserAnswer.of(model.labels, out.posterior, out.label), None)
        labels.append(e.label)
    return labels


def decide_image(model, x: np.ndarray | None) -> str | None:
    """One frame without temporal smoothing: softmax of the trained ensembles, then the threshold."""
    if x is None:
        return None
    scores, _ = score_ensembles(model, initial_ensemble_state(model), x)
    posterior = emission_probabilities(scores, model.hmm.temperature)
    return model.labels[decode_label(posterior, model.hmm.thresholds)]


# ---------------------------------------------------------------- scoring


def _predictions(subject: Subject, read, video, image):
    videos, images = {}, {}
    for test in subject.test_videos:
        a = read(test.path)
        videos[test.path] = FrameLabels(list(a.times), video(a), a.end_s)
    for test in subject.test_images:
        images[test.path] = image(read(test.path))
    return videos, images


def _first(values: list):
    """A still's one frame (None when the analysis has no frame at all)."""
    return values[0] if values else None


def score_custom_subject(subject: Subject, read, blocks: tuple[str, ...], config: TrainConfig):
    """(the subject's result, its trained model): a set trained from the train rows with the real
    training code, then decoded on the test rows as the browser decodes. ``read(path)`` gives a
    media file's Analysis. The one path for custom subjects (``score`` and the tuning command)."""
    recordings, _ = _train_recordings(subject, read)
    model = _train(subject, recordings, blocks, config)
    videos, images = _predictions(subject, read, lambda a: decode_video(model, a.times, a.features),
                                  lambda a: decide_image(model, _first(a.features)))
    return evaluate_subject(subject, videos, images), model


def score(
    manifest_path: Path,
    analyses: Path,
    blocks: tuple[str, ...],
    config: TrainConfig = TrainConfig(),
    *,
    network: Network | None = None,
    blend: float | None = None,
    plan: AnalysisPlan | None = None,
):
    """Score every subject of the manifest on the analyses in ``analyses`` (see the module docstring).
    ``network`` defaults to the app's; ``plan`` (which analysis holds what) defaults to the plan for
    these blocks and this network alone."""
    manifest = parse_manifest(manifest_path)
    network = network or BUILT_IN[DEFAULT_NETWORK]
    if blend is not None and not (math.isfinite(blend) and 0.0 <= blend <= 1.0):
        raise EvalError(f"--blend must be a weight in [0, 1] (0: the personal set alone, 1: the network alone), got {blend:g}")
    plan = plan or plan_analyses(manifest, [blocks], [network])
    results = []
    for subject in manifest.subjects:
        kind = subject_kind(subject)
        if kind == "custom":
            def read(p: Path) -> Analysis:
                return load_analysis(analyses / plan.features_from[p.resolve()], blocks)
            results.append(score_custom_subject(subject, read, blocks, config)[0])
        elif kind == "canonical":
            def read(p: Path) -> Analysis:
                return load_analysis(analyses / plan.network_file(p.resolve(), network), None, network)
            videos, images = _predictions(subject, read, lambda a: decode_canonical_video(a.probabilities),
                                          lambda a: decide_canonical_image(_first(a.probabilities)))
            results.append(evaluate_subject(subject, videos, images, recogniser="canonical", labels=CANONICAL_LABELS,
                                            details={"network": network.name}))
        else:
            results.append(_score_blended(subject, analyses, plan, blocks, config, network, blend))
    return build_report(results, manifest)


def _score_blended(subject: Subject, analyses: Path, plan: AnalysisPlan, blocks, config, network: Network, blend: float | None):
    def read(p: Path) -> Analysis:
        return load_analysis(analyses / plan.network_file(p.resolve(), network), blocks, network)

    recordings, probs = _train_recordings(subject, read)
    model = _train(subject, recordings, blocks, config)

    def run(w: float):
        videos, images = _predictions(
            subject, read, lambda a: decode_blended_video(model, a.features, a.probabilities, w),
            lambda a: decide_blended_image(model, _first(a.features), _first(a.probabilities), w))
        return videos, images

    if blend is not None:
        details = {"network": network.name, "blend": {"weight": blend, "fitted": False}}
        return evaluate_subject(subject, *run(blend), recogniser="blended", details=details)
    try:
        fit = fit_blend_weight(recordings, probs, model, config)
    except ValueError as exc:
        raise EvalError(f"subject {subject.name}: fitting the blend weight: {exc}") from exc
    # The app's fixed weight on the same test rows, so the fit's gain (or loss) is visible.
    at_app = evaluate_subject(subject, *run(CANONICAL_PRIOR_WEIGHT), recogniser="blended").scope
    details = {
        "network": network.name,
        "blend": {
            "weight": fit.weight,
            "fitted": True,
            "objective": fit.objective,
            "curve": [p.as_dict() for p in fit.curve],
            "at_app_weight": {
                "weight": CANONICAL_PRIOR_WEIGHT,
                "accuracy": at_app.accuracy,
                "macro": at_app.macro.as_dict(),
                "pooled": at_app.pooled.scores().as_dict() if at_app.n_videos else None,
            },
        },
    }
    return evaluate_subject(subject, *run(fit.weight), recogniser="blended", details=details)


# ---------------------------------------------------------------- tables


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


def _f(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def format_comparison(rows: list[tuple[str, tuple[str, ...], object]]) -> str:
    """One line per feature set: macro P/R/F1/C-Ratio over intervals, pooled F1, image accuracy."""
    from recognition.features.schema import block_size

    width = max(len("feature set"), *(len(n) for n, _, _ in rows))
    lines = [f"{'feature set':<{width}}  {'dims':>5}  {'P':>5} {'R':>5} {'F1':>5} {'C-Ratio':>7}  {'pooled F1':>9}  {'img acc':>7}"]
    for name, blocks, report in rows:
        o = report.overall
        m = o.macro
        pf1 = o.pooled.scores().f1 if o.n_videos else None
        lines.append(f"{name:<{width}}  {sum(block_size(b) for b in blocks):>5}  {_f(m.precision):>5} {_f(m.recall):>5} "
                     f"{_f(m.f1):>5} {_f(m.c_ratio):>7}  {_f(pf1):>9}  {_f(o.accuracy):>7}")
    return "\n".join(lines) + "\n"


def format_network_comparison(rows: list[tuple[Network, object]]) -> str:
    """One line per canonical network: image accuracy, macro P/R/F1/C-Ratio over video intervals,
    pooled F1, and each blended subject's weight."""
    width = max(len("network"), *(len(n.name) for n, _ in rows))
    lines = [f"{'network':<{width}}  {'img acc':>7} {'images':>7}  {'P':>5} {'R':>5} {'F1':>5} {'C-Ratio':>7}  {'pooled F1':>9}  blend W"]
    for net, report in rows:
        o = report.overall
        m = o.macro
        pf1 = o.pooled.scores().f1 if o.n_videos else None
        conf = o.confusion
        n_img = f"{conf.correct}/{conf.total}" if conf is not None else "-"
        ws = [_f(s.details["blend"]["weight"]) for s in report.per_subject if s.recogniser == "blended"]
        lines.append(f"{net.name:<{width}}  {_f(o.accuracy):>7} {n_img:>7}  {_f(m.precision):>5} {_f(m.recall):>5} {_f(m.f1):>5} "
                     f"{_f(m.c_ratio):>7}  {_f(pf1):>9}  {' / '.join(ws) or '-'}")
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- command line


def _add_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("manifest", type=Path)
    p.add_argument("--blocks", default="+".join(DEFAULT_BLOCKS),
                   help="feature set(s), comma-separated: blocks joined by + (eq5, mesh, blendshapes, hog, lbp, cnn) "
                        "or handcrafted, cnn, handcrafted+cnn")
    p.add_argument("--compare", action="store_true", help="score handcrafted, cnn and handcrafted+cnn: one row each")
    p.add_argument("--canonical", default=None, metavar="faceapi|fer|PATH.onnx",
                   help="the canonical network for subjects without train rows and blended ones (default faceapi, the app's)")
    p.add_argument("--compare-canonical", action="store_true", help="one row per network: face-api, fer (and --canonical's PATH)")
    p.add_argument("--blend", type=float, default=None, metavar="W",
                   help="the blended recogniser's weight of the network, 0..1 (default: fitted by cross-validation)")


def _networks(args) -> list[Network]:
    chosen = resolve_network(args.canonical) if args.canonical else BUILT_IN[DEFAULT_NETWORK]
    if not args.compare_canonical:
        return [chosen]
    nets = [BUILT_IN[k] for k in COMPARED]
    return nets + ([chosen] if chosen not in nets else [])


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m recognition.evaluation.run", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p_plan = sub.add_parser("plan", help="list the analyses to make, as JSON")
    _add_options(p_plan)
    p_score = sub.add_parser("score", help="train, decode and report")
    _add_options(p_score)
    p_score.add_argument("--analyses", type=Path, required=True)
    p_score.add_argument("--json", type=Path, default=None)
    args = ap.parse_args(argv)
    try:
        manifest = parse_manifest(args.manifest)
        sets = parse_feature_sets(",".join(COMPARE) if args.compare else args.blocks)
        networks = _networks(args)
        plan = plan_analyses(manifest, [b for _, b in sets], networks)
        if args.cmd == "plan":
            json.dump([p.as_json() for p in plan.analyses], sys.stdout)
            sys.stdout.write("\n")
            return 0
        for w in manifest.warnings:
            print(f"warning: {w}", file=sys.stderr)
        kw = {"blend": args.blend, "plan": plan}
        if len(networks) > 1:
            if len(sets) > 1:
                raise EvalError("--compare-canonical compares networks on one feature set: drop --compare or give one --blocks set")
            (_, blocks), = sets
            rows = [(n, score(args.manifest, args.analyses, blocks, network=n, **kw)) for n in networks]
            print(f"canonical networks on the same media ({args.manifest.name}; interval scores at IoU >= {rows[0][1].min_iou:g}, "
                  "HMM on; images decided one frame each):")
            print(format_network_comparison(rows))
            doc = {"networks": [{"name": n.name, "key": n.key, "report": report_to_json(r)} for n, r in rows]}
        elif len(sets) == 1:
            (_, blocks), = sets
            report = score(args.manifest, args.analyses, blocks, network=networks[0], **kw)
            if any(subject_kind(s) != "canonical" for s in manifest.subjects):
                print(f"features: {'+'.join(blocks)}")
            print(format_report(report))
            doc = report_to_json(report)
        else:
            rows = [(name, blocks, score(args.manifest, args.analyses, blocks, network=networks[0], **kw)) for name, blocks in sets]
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
    except (EvalError, NetworkError) as exc:
        print(f"eval: {exc}", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
