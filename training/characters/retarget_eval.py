"""Back end of ``npm run eval:retarget`` (seed 001 item 8): how well a character retargets a
performer's canonical expressions, by the seed's retrieval score and by expression fidelity.

The Node command (scripts/eval-retarget.mjs) runs three steps around the browser's work::

    python -m training.characters.retarget_eval plan MANIFEST.csv
        -> JSON list of the media files to analyse (features + face-api's cnn block)
    python -m training.characters.retarget_eval prepare MANIFEST.csv --analyses MAP.json --out Q.json
        -> the query frames: every image row, every 5th frame of a video row's interval, with
           label, subject, eq. 5, cnn features and blendshapes (the browser then renders each
           query's geometric retarget, the blendshapes through the character's rig mapping)
    python -m training.characters.retarget_eval score Q.json --character NAME --geometric DIR \
        [--regressed DIR] [--sequences S.json] [--json OUT]

``prepare --sequences S.json`` also writes every video test recording whole (each frame with a face
from its first labelled interval to its last, with the subject's neutral eq. 5) — the browser runs
each through the app's retarget step per mode (rig regressor, One Euro, key transitions) for the
jitter, and renders each query in regressed mode (seed 002) for its fidelity.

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
    query's label — the render of the geometric mapping, the database entry perceptual
    retrieval picks (the nearest by DeepExpr's φ among the key poses and the user's relabelled
    entries, as the app retrieves: rig/retarget.ts), and the render of regressed mode;
  * intensity agreement (seed 002 §5): per video recording and expression, the Pearson
    correlation over its query frames of the human's probability of that expression (the decided
    expression) and the character CNN's on the retargeted character; averaged over recordings,
    then expressions;
  * jitter: recognition.retrieval.transitions.jitter of the controls the character shows over each
    whole recording, keyed by the decided expression (at rest, across swaps, peak across swaps).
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


def subject_neutrals(queries: list[dict]) -> dict[str, list[float]]:
    """Each subject's neutral eq. 5: the mean over its neutral query frames (as score measures them)."""
    eq5 = {}
    for q in queries:
        if q["label"] == "neutral":
            eq5.setdefault(q["subject"], []).append(q["eq5"])
    return {s: np.mean(np.asarray(v, np.float64), axis=0).tolist() for s, v in eq5.items()}


def sequences(manifest_path: Path, analyses: dict[str, str], queries: list[dict]) -> list[dict]:
    """Every video test recording whole: its frames with a face and eq. 5 from the first labelled
    interval's start to the last one's end, each with its time, eq. 5, decided expression,
    blendshapes and the label of the interval it is in (None between intervals)."""
    rows = canonical_rows(manifest_path)
    subjects = {s.name: s for s in _manifest(manifest_path).subjects}
    neutrals = subject_neutrals(queries)
    out = []
    for subject in sorted({r.subject for r in rows if r.media == "video"}):
        decided_by_path = _expressions(subjects[subject], analyses)
        for path in sorted({r.path for r in rows if r.subject == subject and r.media == "video"}, key=str):
            spans = [r for r in rows if r.path == path and r.subject == subject]
            start = min(r.start_s or 0.0 for r in spans)
            end = max(r.end_s if r.end_s is not None else float("inf") for r in spans)
            records = [json.loads(line) for line in Path(analyses[str(path)]).read_text().splitlines() if line.strip()]
            decided = decided_by_path[str(path)]
            frames = []
            for i, x in enumerate(records):
                t = x["timestampMs"] / 1000
                f = x.get("features") or {}
                if not start <= t < end or x.get("faceCount", 0) < 1 or f.get("eq5") is None or not x.get("blendshapes"):
                    continue
                e = decided[i]
                label = next((r.label for r in spans if (r.start_s or 0.0) <= t < (r.end_s if r.end_s is not None else float("inf"))), None)
                frames.append({"timestampMs": x["timestampMs"], "eq5": f["eq5"], "blendshapes": x["blendshapes"], "label": label,
                               "expression": None if e is None or e.posterior is None else canonical_distribution(e.labels, e.posterior).tolist()})
            if frames and subject in neutrals:
                out.append({"source": str(spans[0].path_text), "subject": subject, "neutral": neutrals[subject], "frames": frames})
    return out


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


def _crops(folder: Path, n: int, what: str) -> np.ndarray:
    from PIL import Image

    files = sorted(Path(folder).glob("*.png"))
    if len(files) != n:
        raise RetargetEvalError(f"{folder}: {len(files)} {what} renders for {n} queries")
    return np.stack([np.asarray(Image.open(f).convert("RGB")) for f in files])


def intensity_agreement(queries: list[dict], character_probs: np.ndarray) -> dict:
    """Per expression, the Pearson r over each video recording's query frames between the human's
    probability of it (the decided expression) and the character CNN's on the retargeted character,
    averaged over recordings (those where both vary); ``overall`` is the mean over expressions."""
    human = np.array([q["expression"] for q in queries], np.float64)
    clips: dict[str, list[int]] = {}
    for i, q in enumerate(queries):
        if "@" in q["source"] and not q["source"].lower().rsplit("@", 1)[0].endswith((".png", ".jpg", ".jpeg")):
            clips.setdefault(q["source"].rsplit("@", 1)[0], []).append(i)
    per_label = {}
    for k, lab in enumerate(CANONICAL_LABELS):
        rs = []
        for idx in clips.values():
            h, c = human[idx, k], character_probs[idx, k]
            if len(idx) > 2 and h.std() > 1e-9 and c.std() > 1e-9:
                rs.append(float(np.corrcoef(h, c)[0, 1]))
        if rs:
            per_label[lab] = round(float(np.mean(rs)), 4)
    return {"overall": round(float(np.mean(list(per_label.values()))), 4) if per_label else None, "per_label": per_label}


def sequence_jitter(runs: list[dict]) -> dict | None:
    """transitions.jitter of each recording's shown controls, averaged over recordings (None values skipped)."""
    from recognition.retrieval.transitions import jitter

    if not runs:
        return None
    parts = [jitter(r["controls"], r["keys"]) for r in runs]
    out = {}
    for key in ("at_rest", "across_swaps", "peak_across_swaps"):
        v = [p[key] for p in parts if p[key] is not None]
        out[key] = round(float(np.mean(v)), 5) if v else None
    return out


def score(queries: list[dict], character: str, geometric_dir: Path, root: Path = DATABASE_DIR, seed: int = 0, log=print,
          data_dir: Path | None = None, regressed_dir: Path | None = None, sequence_runs: dict[str, list[dict]] | None = None) -> dict:
    """The report of one character; the networks train on the key poses and the user's relabels in
    ``data_dir`` (default: the data folder). ``regressed_dir`` holds the regressed-mode render of
    every query (none: the character has no rig regressor); ``sequence_runs`` maps a mode to the
    browser's run of every recording in it ({controls, keys} each)."""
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
    entry_probs = nets.read_crops(db.crops(whole_idx))
    entry_label = np.array([CANONICAL_LABELS[i] for i in entry_probs.argmax(1)])

    eq5 = np.array([q["eq5"] for q in queries], np.float64)
    subjects = sorted({q["subject"] for q in queries})
    neutral = {s: eq5[[i for i, q in enumerate(queries) if q["subject"] == s and q["label"] == "neutral"]].mean(0) for s in subjects}
    human_geo = np.stack([relative_geometry(eq5[i], neutral[q["subject"]]) for i, q in enumerate(queries)])

    geometric_probs = nets.read_crops(_crops(geometric_dir, len(queries), "geometric"))
    geometric_reads = np.array([CANONICAL_LABELS[i] for i in geometric_probs.argmax(1)])
    regressed_probs = nets.read_crops(_crops(regressed_dir, len(queries), "regressed")) if regressed_dir else None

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
    # Seed 002's mode beside seed 001's, for the app's (decision) packs.
    fid_reg = None
    if regressed_probs is not None:
        hit = np.array([CANONICAL_LABELS[i] for i in regressed_probs.argmax(1)]) == np.array([q["label"] for q in queries])
        fid_reg = round(float(hit.mean()), 4)
        main["overall"]["fidelity"]["regressed"] = fid_reg
        for lab, summary in main["per_label"].items():
            summary["fidelity"]["regressed"] = round(float(hit[[q["label"] == lab for q in queries]].mean()), 4)
    picked = whole_idx.searchsorted(np.array(main["entries"]))
    modes = {"geometric": geometric_probs, "perceptual": entry_probs[picked], **({"regressed": regressed_probs} if regressed_probs is not None else {})}
    agreement = {m: intensity_agreement(queries, p) for m, p in modes.items()}
    main["overall"]["intensity_agreement"] = {m: a["overall"] for m, a in agreement.items()}
    for lab, summary in main["per_label"].items():
        summary["intensity_agreement"] = {m: a["per_label"].get(lab) for m, a in agreement.items()}
    if sequence_runs:
        main["overall"]["jitter"] = {m: sequence_jitter(runs) for m, runs in sequence_runs.items()}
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
    o = r["overall"]
    modes = [m for m in ("geometric", "perceptual", "regressed") if m in o.get("intensity_agreement", {})]
    if "regressed" not in o["fidelity"]:
        print(f"(no rig regressor for {r['character']}: regressed mode not scored; npm run rig:train makes one)", file=out)
    print("\nintensity agreement (r, higher is better): " + ", ".join(f"{m} {_fmt(o['intensity_agreement'][m])}" for m in modes), file=out)
    for m, j in (o.get("jitter") or {}).items():
        if j:
            print(f"jitter {m:<10}  at rest {_fmt(j['at_rest'], 4)}  across swaps {_fmt(j['across_swaps'], 4)}  peak across swaps {_fmt(j['peak_across_swaps'], 4)}", file=out)
    for kind, v in r["variants"].items():
        _print_table(v, r["character"], kind, r["subjects"], out)


def _fmt(v, digits: int = 3) -> str:
    return "—" if v is None else f"{v:.{digits}f}"


def _print_table(r: dict, character: str, kind: str, subjects: list[str], out) -> None:
    print(f"\n{character}, expression feature {kind}: α {r['alpha']}, β {r['beta']} (chosen on the other characters); subjects {', '.join(subjects)}", file=out)
    print(f"{'expression':<10}{'frames':>7}   retrieval score (lower is better)       fidelity", file=out)
    print(f"{'':<10}{'':>7}   {'geometric':>9} {'expression':>10} {'deepexpr':>9}   {'geometric':>9} {'perceptual':>10} {'regressed':>9}", file=out)
    for lab, s in [*r["per_label"].items(), ("overall", r["overall"])]:
        rs, fd = s["retrieval_score"], s["fidelity"]
        print(f"{lab:<10}{s['frames']:>7}   {rs['geometric']:>9.3f} {rs['expression']:>10.3f} {rs['deepexpr']:>9.3f}   {fd['geometric']:>9.3f} {fd['perceptual']:>10.3f} {_fmt(fd.get('regressed')):>9}", file=out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.characters.retarget_eval")
    sub = p.add_subparsers(dest="step", required=True)
    a = sub.add_parser("plan")
    a.add_argument("manifest", type=Path)
    b = sub.add_parser("prepare")
    b.add_argument("manifest", type=Path)
    b.add_argument("--analyses", type=Path, required=True)
    b.add_argument("--out", type=Path, required=True)
    b.add_argument("--sequences", type=Path, default=None, help="also write every video recording whole here (for jitter)")
    c = sub.add_parser("score")
    c.add_argument("queries", type=Path)
    c.add_argument("--character", required=True)
    c.add_argument("--geometric", type=Path, required=True)
    c.add_argument("--databases", type=Path, default=DATABASE_DIR)
    c.add_argument("--json", type=Path, default=None)
    c.add_argument("--regressed", type=Path, default=None, help="folder of each query's regressed-mode render")
    c.add_argument("--sequences", type=Path, default=None, help="the browser's runs of each recording per mode (JSON)")
    c.add_argument("--data-dir", type=Path, default=None, help="data folder holding the user's relabels (default: MIMIC_DATA_DIR or data)")
    args = p.parse_args(argv)
    try:
        if args.step == "plan":
            print(json.dumps(plan(args.manifest)))
        elif args.step == "prepare":
            analyses = json.loads(args.analyses.read_text())
            queries = prepare(args.manifest, analyses)
            args.out.write_text(json.dumps(queries))
            if args.sequences:
                args.sequences.write_text(json.dumps({"neutrals": subject_neutrals(queries), "recordings": sequences(args.manifest, analyses, queries)}))
        else:
            r = score(json.loads(args.queries.read_text()), args.character, args.geometric, root=args.databases, log=lambda s: print(s, file=sys.stderr),
                      data_dir=args.data_dir, regressed_dir=args.regressed,
                      sequence_runs=json.loads(args.sequences.read_text()) if args.sequences else None)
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
