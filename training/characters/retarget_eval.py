"""Back end of ``npm run eval:retarget`` (seed 001 item 8): how well a character retargets a
performer's canonical expressions, by the seed's retrieval score and by expression fidelity.

The Node command (scripts/eval-retarget.mjs) runs three steps around the browser's work::

    python -m training.characters.retarget_eval plan MANIFEST.csv
        -> JSON list of the media files to analyse (features + face-api's cnn block)
    python -m training.characters.retarget_eval prepare MANIFEST.csv --analyses MAP.json --out Q.json
        -> the query frames: every image row, every 5th frame of a video row's interval, with
           label, subject, eq. 5, cnn features and blendshapes (the browser then renders each
           query's geometric retarget, the blendshapes through the character's rig mapping)
    python -m training.characters.retarget_eval score Q.json --character NAME --geometric DIR [--json OUT]

Scoring (DESIGN §7; recognition/retrieval/metrics.py):
  * expression features: FC6 of the shared network (face-api's conv layers kept, FC layers trained
    on the characters' key poses; training.characters.models) for the human frame and for every
    database render alike, as distributions, compared by Jensen–Shannon distance;
  * geometry: eq. 5 relative to each face's own neutral (the subject's neutral frames; the
    character's rest render);
  * retrieval score: the normalised average rank of the database entries of the query's
    expression (relevant = key poses labelled that expression, the part of the database whose
    labels hold by construction), for geometry only (α 0, β 1), expression only (1, 0) and
    DeepExpr (α, β) — α, β chosen by the same score on the *other* characters (each one's key
    poses queried, through a shared network trained without it, against another's), never on
    human faces;
  * fidelity: the share of query frames whose retargeted character the character CNN reads as the
    query's label — the render of the geometric mapping, and the database entry perceptual
    retrieval picks (the nearest by DeepExpr's φ among the key poses and the user's relabelled
    entries, as the app retrieves: rig/retarget.ts).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from common.character_labels import LabelsError
from recognition.canonical.labels import CANONICAL_LABELS
from recognition.evaluation.manifest import ManifestError, parse_manifest
from recognition.retrieval.metrics import canonical_distribution, expression_distribution, geometric_distances, geometry_scale, js_distances, normalised_rank, relative_geometry, scaled_geometry

from .database import DATABASE_DIR, DatabaseError, database_names, load_database

VIDEO_STEP = 5
ALPHAS = tuple(round(0.1 * i, 1) for i in range(11))
#: Key poses per character queried when choosing α, β.
TUNE_QUERIES = 200


class RetargetEvalError(ValueError):
    pass


def _manifest(manifest_path: Path):
    try:
        return parse_manifest(manifest_path)
    except ManifestError as e:
        raise RetargetEvalError(str(e)) from e


def canonical_rows(manifest_path: Path):
    """The test rows labelled with a canonical expression (the query frames), checked: every
    subject has a neutral test row, and a subject with train rows trains canonical labels only."""
    m = _manifest(manifest_path)
    rows = [r for r in m.rows if r.role == "test" and r.label in CANONICAL_LABELS]
    if not rows:
        raise RetargetEvalError(f"{manifest_path}: no test row is labelled with a canonical expression ({', '.join(CANONICAL_LABELS)})")
    subjects = {r.subject for r in rows}
    lacking = sorted(s for s in subjects if not any(r.subject == s and r.label == "neutral" for r in rows))
    if lacking:
        raise RetargetEvalError(f"{manifest_path}: subject(s) {', '.join(lacking)} have no neutral test row; the geometry is measured from each face's own neutral")
    for s in m.subjects:
        custom = sorted({r.label for r in s.train if r.label not in CANONICAL_LABELS})
        if custom:
            raise RetargetEvalError(f"{manifest_path}: subject {s.name} trains {', '.join(custom)}, which are not canonical expressions; "
                                    "retargeting reads the performer's canonical expressions (train rows, if any, calibrate them as \"Teach Mimic your face\" does)")
    return rows


def plan(manifest_path: Path) -> list[str]:
    """Every media file the queries or a subject's calibration (train rows) need analysed."""
    canonical_rows(manifest_path)
    return sorted({str(r.path) for r in _manifest(manifest_path).rows})


def _expressions(subject, analyses: dict[str, str]) -> dict[str, list]:
    """Per media file of the subject's test rows, the app's expression of every analysed frame
    (recognition.classify.decision; None without a face): the canonical network's smoothed
    posterior for a subject without train rows, the calibration set blended with it for a subject
    with train rows — what FrameResult.expression carries in the app. Stills are one frame each."""
    from recognition.evaluation import canonical as rec
    from recognition.evaluation.networks import DEFAULT_NETWORK, resolve_network
    from recognition.evaluation.run import DEFAULT_BLOCKS, EvalError, _train, _train_recordings, load_analysis
    from recognition.classify.train import TrainConfig

    network = resolve_network(DEFAULT_NETWORK)
    # The set's feature blocks only where a set is trained; the network's probabilities always.
    blocks = DEFAULT_BLOCKS if subject.train else None

    def read(path: Path):
        return load_analysis(Path(analyses[str(path)]), blocks, network)

    model = None
    try:
        if subject.train:
            recordings, _ = _train_recordings(subject, read)
            model = _train(subject, recordings, DEFAULT_BLOCKS, TrainConfig())
        out = {}
        for path in {r.path for r in subject.test}:
            a = read(path)
            image = len(a.times) == 1 and any(r.path == path and r.media == "image" for r in subject.test)
            if model is None:
                out[str(path)] = [None if p is None else rec.Expression("", "canonical", CANONICAL_LABELS, p) for p in a.probabilities] if image \
                    else rec.canonical_video_expressions(a.probabilities)
            elif image:
                out[str(path)] = [rec.blended_image_expression(model, a.features[0], a.probabilities[0], rec.CANONICAL_PRIOR_WEIGHT)]
            else:
                out[str(path)] = rec.blended_video_expressions(model, a.features, a.probabilities, rec.CANONICAL_PRIOR_WEIGHT)
        return out
    except EvalError as e:
        raise RetargetEvalError(str(e)) from e


def prepare(manifest_path: Path, analyses: dict[str, str]) -> list[dict]:
    rows = canonical_rows(manifest_path)
    subjects = {s.name: s for s in _manifest(manifest_path).subjects}
    expressions = {name: _expressions(subjects[name], analyses) for name in sorted({r.subject for r in rows})}
    queries = []
    for r in rows:
        records = [json.loads(line) for line in Path(analyses[str(r.path)]).read_text().splitlines() if line.strip()]
        decided = expressions[r.subject][str(r.path)]
        if r.media == "image":
            picked = list(enumerate(records[:1]))
        else:
            inside = [(i, x) for i, x in enumerate(records) if (r.start_s is None or r.start_s <= x["timestampMs"] / 1000 < r.end_s)]
            picked = inside[::VIDEO_STEP]
        for i, x in picked:
            f = x.get("features") or {}
            if x.get("faceCount", 0) < 1 or f.get("eq5") is None or f.get("cnn") is None:
                continue
            probs = (x.get("canonical") or {}).get("probabilities")
            e = decided[i]
            queries.append({"source": f"{r.path_text}@{x['timestampMs']}", "subject": r.subject, "label": r.label, "eq5": f["eq5"], "cnn": f["cnn"],
                            "probabilities": probs, "blendshapes": x["blendshapes"],
                            "expression": None if e is None or e.posterior is None else canonical_distribution(e.labels, e.posterior).tolist(),
                            "calibrated": bool(subjects[r.subject].train)})
    if not queries:
        raise RetargetEvalError(f"{manifest_path}: the landmarker found no face in any labelled frame")
    return queries


def _distributions(features: np.ndarray) -> np.ndarray:
    return np.stack([expression_distribution(f) for f in features])


def _phi(js: np.ndarray, geo: np.ndarray, alpha: float, beta: float) -> np.ndarray:
    top = float(geo.max())
    return alpha * js + beta * (geo / top if top > 0 else geo)


class Side:
    """A set of faces for retrieval: expression distributions, relative geometry, labels.

    Geometry is compared in units of the database's spread (``scale``, metrics.geometry_scale of
    the character's whole database: fitted on the database alone, as the app does); a subset keeps
    its parent's scale, so the key poses are measured exactly as in the whole database.
    """

    def __init__(self, expressions: np.ndarray, geometry: np.ndarray, labels: list[str | None], scale: np.ndarray | None = None):
        self.expressions = expressions
        self.geometry = geometry
        self.scale = geometry_scale(geometry) if scale is None else scale
        self.scaled = scaled_geometry(geometry, self.scale)
        self.labels = np.array([x if x is not None else "" for x in labels])

    def distances(self, expression: np.ndarray, geometry: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return js_distances(expression, self.expressions), geometric_distances(scaled_geometry(geometry, self.scale), self.scaled)

    def subset(self, mask: np.ndarray) -> Side:
        return Side(self.expressions[mask], self.geometry[mask], list(self.labels[mask]), self.scale)


#: What "expression feature" means. ``decision`` (the app's): the performer's expression as the app
#: decides it (FrameResult.expression: the canonical network's smoothed posterior, or a calibration
#: set blended with it) against the shared network's posterior of each render — one distribution
#: over the same seven expressions on both sides. ``fc6`` (the seed's): the shared network's FC6 for
#: both sides; kept as a variant, since FC6 trained on characters alone transfers poorly to faces.
FEATURE_KINDS = ("decision", "fc6")


def character_sides(db, nets, kind: str = "fc6") -> tuple[Side, np.ndarray, Side]:
    """(every entry whose eq. 5 is defined, their database indices, the key poses among them): the
    shared network run once over the database, the key poses a subset of the same rows."""
    from .features import hcnn_outputs

    idx = np.flatnonzero(~np.isnan(db.eq5).any(1))
    features = hcnn_outputs(db)[0][idx]
    expr = _distributions(nets.expression_features(features) if kind == "fc6" else nets.shared_probabilities(features))
    geo = np.stack([relative_geometry(v, db.neutral_eq5) for v in db.eq5[idx]])
    whole = Side(expr, geo, [db.labels[i] for i in idx])
    return whole, idx, whole.subset(db.label_indices()[idx] >= 0)


def character_side(db, nets, keys_only: bool, kind: str = "fc6") -> tuple[Side, np.ndarray]:
    whole, idx, keys = character_sides(db, nets, kind)
    return (keys, idx[db.label_indices()[idx] >= 0]) if keys_only else (whole, idx)


def choose_weights(others: list, nets, kind: str = "fc6", seed: int = 0, heads=None, log=print) -> tuple[float, float, dict]:
    """α (β = 1 − α) with the best mean retrieval score between the other characters.

    Each query character is seen through a shared network trained without it (``heads`` maps a
    character to such networks), the database character through ``nets``: at run time the human
    side is a face the character networks never saw, so the tuning must not give the expression
    term an in-sample advantage the human frames will not have.
    """
    if len(others) < 2:
        raise RetargetEvalError("choosing α, β needs two other characters' databases (npm run characters:db)")
    sides = [character_side(db, nets, True, kind)[0] for db in others]
    queries = [character_side(db, heads[db.character] if heads else nets, True, kind)[0] for db in others]
    rng = np.random.default_rng(seed)
    totals = {a: [] for a in ALPHAS}
    for qi, q in enumerate(queries):
        pick = rng.choice(len(q.labels), size=min(TUNE_QUERIES, len(q.labels)), replace=False)
        for di, d in enumerate(sides):
            if di == qi:
                continue
            for k in pick:
                js, geo = d.distances(q.expressions[k], q.geometry[k])
                rel = d.labels == q.labels[k]
                for a in ALPHAS:
                    totals[a].append(normalised_rank(_phi(js, geo, a, round(1 - a, 1)), rel))
    means = {a: float(np.mean(v)) for a, v in totals.items()}
    best = min(ALPHAS, key=lambda a: (means[a], -a))
    log(f"{kind}: α, β from {', '.join(db.character for db in others)}: α {best}, β {round(1 - best, 1)} (score {means[best]:.3f}; geometry only {means[0.0]:.3f}, expression only {means[1.0]:.3f})")
    return best, round(1 - best, 1), {str(a): round(m, 4) for a, m in means.items()}


def tuning_heads(character: str, dbs: dict, seed: int = 0, cache_dir: Path = DATABASE_DIR / "networks", relabels=None, log=print) -> dict | None:
    """For each character but `character`, the shared network trained on every database in `dbs`
    except that one (choose_weights' query side); None when fewer than two others exist."""
    from .models import head_only

    names = list(dbs)
    others = [n for n in names if n != character]
    if len(others) < 2:
        return None
    return {o: head_only([dbs[n] for n in names if n != o], seed=seed, cache_dir=cache_dir, log=log, relabels=relabels) for o in others}


def score(queries: list[dict], character: str, geometric_dir: Path, root: Path = DATABASE_DIR, seed: int = 0, log=print,
          data_dir: Path | None = None) -> dict:
    """The report of one character; the networks train on the key poses and the user's relabels in
    ``data_dir`` (default: the data folder)."""
    from PIL import Image

    from .models import applied_relabels, character_networks

    names = database_names(root)
    if character not in names:
        raise RetargetEvalError(f"no expression database for {character!r} in {root} (have: {', '.join(names) or 'none'}); make it with npm run characters:db -- --character {character}")
    dbs = {n: load_database(root / n) for n in names}
    relabels = applied_relabels(list(dbs.values()), data_dir=data_dir)
    nets = character_networks([dbs[n] for n in names], seed=seed, cache_dir=root / "networks", log=log, relabels=relabels)
    db = dbs[character]
    if any(q.get("expression") is None for q in queries):
        raise RetargetEvalError("a query frame has no expression: prepare the queries again (python -m training.characters.retarget_eval prepare)")
    # Each side once per feature kind: every entry with eq. 5, and its key poses as a subset of it.
    sides = {kind: character_sides(db, nets, kind) for kind in FEATURE_KINDS}
    whole_idx = sides["fc6"][1]
    # What the app retrieves from (rig/retarget.ts createRetriever): key poses and the user's relabels, not network-only labels.
    trusted = (db.label_indices()[whole_idx] >= 0) | np.isin(whole_idx, list(relabels.get(character, {})))
    reads = nets.read_crops(db.crops(whole_idx)).argmax(1)
    entry_label = np.array([CANONICAL_LABELS[i] for i in reads])

    eq5 = np.array([q["eq5"] for q in queries], np.float64)
    subjects = sorted({q["subject"] for q in queries})
    neutral = {s: eq5[[i for i, q in enumerate(queries) if q["subject"] == s and q["label"] == "neutral"]].mean(0) for s in subjects}
    human_geo = np.stack([relative_geometry(eq5[i], neutral[q["subject"]]) for i, q in enumerate(queries)])

    files = sorted(Path(geometric_dir).glob("*.png"))
    if len(files) != len(queries):
        raise RetargetEvalError(f"{geometric_dir}: {len(files)} geometric renders for {len(queries)} queries")
    geometric_crops = np.stack([np.asarray(Image.open(f).convert("RGB")) for f in files])
    geometric_reads = np.array([CANONICAL_LABELS[i] for i in nets.read_crops(geometric_crops).argmax(1)])

    others = [dbs[n] for n in names if n != character]
    heads = tuning_heads(character, dbs, seed=seed, cache_dir=root / "networks", relabels=relabels, log=log)
    results = {}
    for kind in FEATURE_KINDS:
        alpha, beta, tuning = choose_weights(others, nets, kind, seed=seed, heads=heads, log=log)
        whole, _, keys = sides[kind]
        if kind == "fc6":
            human_expr = _distributions(nets.expression_features(np.array([q["cnn"] for q in queries], np.float32)))
        else:
            human_expr = _distributions(np.array([q["expression"] for q in queries], np.float64))
        rows = _rows(queries, keys, whole, whole_idx, human_expr, human_geo, alpha, beta, entry_label, geometric_reads, character, trusted)
        results[kind] = {"alpha": alpha, "beta": beta, "alpha_tuning": tuning, **_summaries(rows)}
    main = results["decision"]
    calibrated = sorted({q["subject"] for q in queries if q.get("calibrated")})
    return {"character": character, "expression_feature": "decision", **main, "subjects": subjects, "calibrated_subjects": calibrated,
            "variants": {k: v for k, v in results.items() if k != "decision"}}


def _rows(queries, keys, whole, whole_idx, human_expr, human_geo, alpha, beta, entry_label, geometric_reads, character, trusted) -> list[dict]:
    rows = []
    for i, q in enumerate(queries):
        js, geo = keys.distances(human_expr[i], human_geo[i])
        rel = keys.labels == q["label"]
        if not rel.any():
            raise RetargetEvalError(f"{character}'s database has no key pose labelled {q['label']}")
        wjs, wgeo = whole.distances(human_expr[i], human_geo[i])
        phi = _phi(wjs[trusted], wgeo[trusted], alpha, beta)
        picked = int(np.flatnonzero(trusted)[int(np.argmin(phi))])
        rows.append({
            "label": q["label"],
            "geometric": normalised_rank(_phi(js, geo, 0.0, 1.0), rel),
            "expression": normalised_rank(_phi(js, geo, 1.0, 0.0), rel),
            "deepexpr": normalised_rank(_phi(js, geo, alpha, beta), rel),
            "fidelity_geometric": float(geometric_reads[i] == q["label"]),
            "fidelity_perceptual": float(entry_label[picked] == q["label"]),
            "entry": int(whole_idx[picked]),
        })
    return rows


def _summaries(rows: list[dict]) -> dict:
    def summary(rs):
        mean = lambda k: round(float(np.mean([r[k] for r in rs])), 4)  # noqa: E731
        return {"frames": len(rs), "retrieval_score": {k: mean(k) for k in ("geometric", "expression", "deepexpr")},
                "fidelity": {"geometric": mean("fidelity_geometric"), "perceptual": mean("fidelity_perceptual")}}

    return {
        "overall": summary(rows),
        "per_label": {lab: summary([r for r in rows if r["label"] == lab]) for lab in CANONICAL_LABELS if any(r["label"] == lab for r in rows)},
        "entries": [r["entry"] for r in rows],
    }


def print_report(r: dict, out=sys.stdout) -> None:
    _print_table(r, r["character"], r["expression_feature"], r["subjects"], out)
    for kind, v in r["variants"].items():
        _print_table(v, r["character"], kind, r["subjects"], out)


def _print_table(r: dict, character: str, kind: str, subjects: list[str], out) -> None:
    print(f"\n{character}, expression feature {kind}: α {r['alpha']}, β {r['beta']} (chosen on the other characters); subjects {', '.join(subjects)}", file=out)
    print(f"{'expression':<10}{'frames':>7}   retrieval score (lower is better)       fidelity", file=out)
    print(f"{'':<10}{'':>7}   {'geometric':>9} {'expression':>10} {'deepexpr':>9}   {'geometric':>9} {'perceptual':>10}", file=out)
    for lab, s in [*r["per_label"].items(), ("overall", r["overall"])]:
        rs, fd = s["retrieval_score"], s["fidelity"]
        print(f"{lab:<10}{s['frames']:>7}   {rs['geometric']:>9.3f} {rs['expression']:>10.3f} {rs['deepexpr']:>9.3f}   {fd['geometric']:>9.3f} {fd['perceptual']:>10.3f}", file=out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.characters.retarget_eval")
    sub = p.add_subparsers(dest="step", required=True)
    a = sub.add_parser("plan")
    a.add_argument("manifest", type=Path)
    b = sub.add_parser("prepare")
    b.add_argument("manifest", type=Path)
    b.add_argument("--analyses", type=Path, required=True)
    b.add_argument("--out", type=Path, required=True)
    c = sub.add_parser("score")
    c.add_argument("queries", type=Path)
    c.add_argument("--character", required=True)
    c.add_argument("--geometric", type=Path, required=True)
    c.add_argument("--databases", type=Path, default=DATABASE_DIR)
    c.add_argument("--json", type=Path, default=None)
    c.add_argument("--data-dir", type=Path, default=None, help="data folder holding the user's relabels (default: MIMIC_DATA_DIR or data)")
    args = p.parse_args(argv)
    try:
        if args.step == "plan":
            print(json.dumps(plan(args.manifest)))
        elif args.step == "prepare":
            args.out.write_text(json.dumps(prepare(args.manifest, json.loads(args.analyses.read_text()))))
        else:
            r = score(json.loads(args.queries.read_text()), args.character, args.geometric, root=args.databases, log=lambda s: print(s, file=sys.stderr),
                      data_dir=args.data_dir)
            print_report(r)
            if args.json:
                args.json.parent.mkdir(parents=True, exist_ok=True)
                args.json.write_text(json.dumps(r, indent=2) + "\n")
    except (RetargetEvalError, DatabaseError, LabelsError) as e:
        print(f"eval:retarget: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
