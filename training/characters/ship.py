"""What the browser needs to retarget perceptually (docs/formats/retarget-pack.md), in one command:

    python -m training.characters.ship [--root .cache/characters] [--out models/characters]
        [--characters pip,grumbold,fennick] [--data-dir DIR]
    python -m training.characters.ship vectors [--check]

The first trains (or loads from the cache, training.characters.models) the shared network and the
character CNN on every database in ``--root`` — key poses plus the user's relabels in
``--data-dir`` (default: the data folder) — exactly as ``retarget_eval.score`` does, and writes into
``--out``:

    shared_expression.onnx (+ .json sidecar)  the shared network's FC layers, input normalisation
                               folded in: features [N, 256] -> fc6 [N, 64], probabilities [N, 7];
                               checked with onnxruntime against torch on every database's features
    <character>.pack.json + .pack.bin   per shipped character: every entry with eq. 5, its
                               expression distribution through that ONNX (``--expression-feature``:
                               ``decision``, the default, its posterior over the seven expressions,
                               which the browser compares with the performer's expression as the
                               app decides it; ``fc6``, the seed's shared feature), relative
                               geometry, controls, label and label source; α, β chosen on the
                               other characters (retarget_eval.choose_weights, the same feature
                               kind); geometryScale
                               (metrics.geometry_scale of the pack's geometry, which the browser's
                               retrieval divides by)
    MODEL_CARD_characters.md, SHA256SUMS (``sha256sum -c`` format; setup checks it)

Nothing time- or machine-dependent is written: with the same databases, relabels and cached
networks a rerun gives the same bytes.

``vectors`` writes tests/vectors/retarget.v1.json from the shipped packs (no database needed):
the first 50 entries of pip's pack as the database, 5 queries taken from grumbold's and fennick's
pack entries (already a distribution and relative geometry), and what
recognition.retrieval.metrics.deepexpr_distances gives for each at pip's α, β and at α 0.5, β 0.5
(plus the first query at geometry only and expression only, where not already there); each
twice: ``expect`` on the geometry as it is, ``expectScaled`` with both sides' geometry divided by
the pack's geometryScale (metrics.scaled_geometry; what web/src/rig/retarget.ts searches), every
database entry a candidate. Layout: {format, version, generator, tolerance: {abs, rel}, pack:
{character, binarySha256, entries, alpha, beta, geometryScale: [10]}, database: [{index,
expression: [64], geometry: [10]}], cases: [{name, query: {expression: [64], geometry: [10]},
alpha, beta, expect and expectScaled: {best (position in database), bestIndex (its database
entry), phi, distances: [50]}}]}. Inputs are written to 9 significant digits and
the expectations computed from the written values; match |actual − expected| ≤ abs +
rel·|expected|; every best entry leads the next by more than 1e-6. ``--check`` only compares.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path

import numpy as np

from common.character_labels import LabelsError
from recognition.canonical.labels import CANONICAL_LABELS
from recognition.retrieval.metrics import deepexpr_distances, expression_distribution, geometry_scale, relative_geometry, scaled_geometry

from .database import DATABASE_DIR, ROOT, DatabaseError, database_names, load_database
from .labels import LABEL_SOURCES, USER, entry_labels, training_labels
from .retarget_eval import RetargetEvalError

COMMAND = "PYTHONPATH=. .venv/bin/python -m training.characters.ship"
SHIPPED = ("pip", "grumbold", "fennick")
OUT_DIR = ROOT / "models" / "characters"
ONNX_FILE = "shared_expression.onnx"
CARD_FILE = "MODEL_CARD_characters.md"
SUMS_FILE = "SHA256SUMS"
OPSET = 17
INPUT_NAME = "features"
OUTPUT_NAMES = ("fc6", "probabilities")
#: onnxruntime against torch on the real features; float32 rounding is ~1e-6.
TOLERANCE_ABS = 1e-4
PACK_FORMAT = "mimic.retarget-pack"
PACK_VERSION = 2
#: What a pack's expression distributions are (retarget_eval.FEATURE_KINDS): "decision" (the app's
#: expression over the seven canonical expressions, against the shared network's posterior of each
#: entry; chosen on Hopper's calibration take, a dev set no gate scores) or the seed's "fc6".
EXPRESSION_FEATURES = ("decision", "fc6")
DEFAULT_EXPRESSION_FEATURE = "decision"
#: Seed of the networks and of choose_weights' query draw (retarget_eval.score's default).
SEED = 0
BATCH = 512

VECTORS_FORMAT = "mimic.retarget-vectors"
VECTORS_VERSION = 1
VECTORS_GENERATOR = "python -m training.characters.ship vectors"
VECTORS_FILE = ROOT / "tests" / "vectors" / "retarget.v1.json"
VECTORS_TOLERANCE = {"abs": 1e-9, "rel": 1e-7}
VECTOR_ENTRIES = 50
VECTOR_QUERIES = 5


class ShipError(ValueError):
    pass


def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


# ---------------------------------------------------------------------------------------------
# The shared network as ONNX


def export_head(nets, path: Path, example: np.ndarray) -> None:
    """shared_expression.onnx: (features − mean) / std -> SharedHead -> (fc6 after ReLU, softmax)."""
    import warnings

    import onnx
    import torch

    class Exported(torch.nn.Module):
        def __init__(self):
            super().__init__()
            self.head = nets.head
            self.register_buffer("mean", torch.from_numpy(np.asarray(nets.mean, np.float32)))
            self.register_buffer("std", torch.from_numpy(np.asarray(nets.std, np.float32)))

        def forward(self, x):
            logits, h = self.head((x - self.mean) / self.std)
            return h, torch.softmax(logits, dim=1)

    module = Exported().eval()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".part.onnx")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript exporter's deprecation notice (dynamo needs onnxscript)
        torch.onnx.export(module, (torch.from_numpy(np.ascontiguousarray(example[:2], np.float32)),), str(tmp), dynamo=False,
                          opset_version=OPSET, input_names=[INPUT_NAME], output_names=list(OUTPUT_NAMES),
                          dynamic_axes={n: {0: "batch"} for n in (INPUT_NAME, *OUTPUT_NAMES)}, do_constant_folding=True)
    m = onnx.load(str(tmp))
    m.doc_string = ("Mimic's shared expression network (seed 001): FC6 (256 -> 64, ReLU) and FC7 (64 -> 7) over face-api's "
                    "256 `features`, normalisation inside the graph; made by python -m training.characters.ship.")
    del m.metadata_props[:]
    for k, v in {"labels": json.dumps(list(CANONICAL_LABELS)), "input": "face-api FaceExpressionNet `features` [N, 256], raw",
                 "outputs": "fc6 [N, 64] after ReLU; probabilities [N, 7] softmax in labels order"}.items():
        m.metadata_props.add(key=k, value=v)
    onnx.checker.check_model(m, full_check=True)
    onnx.save(m, str(tmp))
    tmp.replace(path)


def onnx_outputs(path: Path, features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(fc6, probabilities) of the exported network in onnxruntime (CPU)."""
    import onnxruntime as ort

    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    fc6, probs = [], []
    for i in range(0, len(features), BATCH):
        f, p = sess.run(list(OUTPUT_NAMES), {INPUT_NAME: np.ascontiguousarray(features[i:i + BATCH], np.float32)})
        fc6.append(f)
        probs.append(p)
    return np.concatenate(fc6), np.concatenate(probs)


def verify_onnx(nets, path: Path, features: np.ndarray) -> dict:
    """Max |onnxruntime − torch| of both outputs on `features`; raises past TOLERANCE_ABS."""
    fc6, probs = onnx_outputs(path, features)
    res = {"fc6": float(np.abs(fc6 - nets.expression_features(features)).max()),
           "probabilities": float(np.abs(probs - nets.shared_probabilities(features)).max())}
    worst = max(res.values())
    if not worst <= TOLERANCE_ABS:
        raise ShipError(f"{path}: onnxruntime differs from torch by {worst:.3g} (tolerance {TOLERANCE_ABS}); the export is wrong, do not ship it")
    return {"onnxruntime_vs_torch_max_abs": res, "inputs_checked": int(len(features)), "tolerance_abs": TOLERANCE_ABS}


def write_sidecar(path: Path, check: dict, training: dict) -> dict:
    import onnx
    import onnxruntime
    import torch

    side = {
        "file": path.name,
        "sha256": sha256(path),
        "bytes": path.stat().st_size,
        "format": f"ONNX, opset {OPSET}, float32",
        "task": "the shared expression feature (FC6) and 7-class expression of a face, human or character, from face-api's features",
        "labels": list(CANONICAL_LABELS),
        "inputs": [{"name": INPUT_NAME, "shape": ["batch", 256], "dtype": "float32",
                    "meaning": "face-api FaceExpressionNet's `features` output (models/canonical/face_expression.onnx; the `cnn` feature block), raw"}],
        "outputs": [
            {"name": "fc6", "shape": ["batch", 64], "dtype": "float32",
             "meaning": "FC6 after ReLU: the shared expression feature; as a distribution (recognition.retrieval.metrics.expression_distribution) it is a pack's `expression`"},
            {"name": "probabilities", "shape": ["batch", len(CANONICAL_LABELS)], "dtype": "float32", "meaning": "softmax over labels"},
        ],
        "preprocessing": {"in_graph": True, "formula": "(features - mean) / std, per feature, mean and std of the training entries' features"},
        "training": training,
        "tools": {"torch": torch.__version__, "onnx": onnx.__version__, "onnxruntime": onnxruntime.__version__, "numpy": np.__version__},
        "verification": check,
        "command": COMMAND,
        "model_card": CARD_FILE,
    }
    out = path.with_name(path.name + ".json")
    out.write_text(json.dumps(side, indent=2, ensure_ascii=False) + "\n")
    return side


# ---------------------------------------------------------------------------------------------
# Packs


def pack_arrays(db, expression: np.ndarray, reads: np.ndarray, relabels: dict[int, str]) -> dict[str, np.ndarray]:
    """A character's pack arrays (docs/formats/retarget-pack.md) from every entry's expression
    feature (the ONNX's posterior or FC6) and the character CNN's reads; entries whose eq. 5 is
    undefined are left out."""
    if len(db) > np.iinfo(np.uint16).max + 1:
        raise ShipError(f"{db.character}: {len(db)} entries do not fit the pack's uint16 index")
    if db.controls.min() < 0 or db.controls.max() > 1:
        raise ShipError(f"{db.character}: rig controls outside [0, 1] ({db.controls.min():.3g}..{db.controls.max():.3g}); the pack stores them × 255 as uint8")
    idx = np.flatnonzero(~np.isnan(db.eq5).any(1))
    labels, sources = entry_labels(db, reads, relabels)
    return {
        "index": idx.astype("<u2"),
        "expression": np.stack([expression_distribution(f) for f in expression[idx]]).astype("<f4"),
        "geometry": np.stack([relative_geometry(v, db.neutral_eq5) for v in db.eq5[idx]]).astype("<f4"),
        # Half up, as JavaScript's Math.round would.
        "controls": np.floor(db.controls[idx].astype(np.float64) * 255 + 0.5).astype(np.uint8),
        "label": labels[idx].astype(np.uint8),
        "labelSource": sources[idx].astype(np.uint8),
    }


def pack_geometry_scale(db) -> np.ndarray:
    """metrics.geometry_scale of the pack's entries' relative geometry, in float64 exactly as
    retarget_eval's Side fits it (so the browser measures geometry as α, β were chosen)."""
    idx = np.flatnonzero(~np.isnan(db.eq5).any(1))
    return geometry_scale(np.stack([relative_geometry(v, db.neutral_eq5) for v in db.eq5[idx]]))


PACK_ARRAYS = ("index", "expression", "geometry", "controls", "label", "labelSource")
DTYPES = {"uint8": "u1", "uint16": "<u2", "float32": "<f4"}


def write_pack(out: Path, db, arrays: dict[str, np.ndarray], alpha: float, beta: float, tuning: dict, networks: dict,
               feature: str = DEFAULT_EXPRESSION_FEATURE) -> dict:
    """<character>.pack.bin (the arrays back to back, each at a multiple of 4 bytes) and .pack.json."""
    blob = bytearray()
    listed = []
    for name in PACK_ARRAYS:
        a = arrays[name]
        dtype = {"u1": "uint8", "u2": "uint16", "f4": "float32"}[a.dtype.str[1:]]
        blob += np.ascontiguousarray(a, DTYPES[dtype]).tobytes()
        blob += b"\0" * (-len(blob) % 4)
        listed.append({"name": name, "dtype": dtype, "shape": list(a.shape)})
    bin_path = out / f"{db.character}.pack.bin"
    bin_path.write_bytes(bytes(blob))
    m = db.manifest
    doc = {
        "format": PACK_FORMAT, "version": PACK_VERSION,
        "character": db.character, "displayName": m.get("displayName", db.character),
        "database": {"seed": m["seed"], "count": m["count"], "planVersion": int(m.get("planVersion", m["version"])), "key": m["key"]},
        "controlNames": list(m["controlNames"]), "eq5Names": list(m["eq5Names"]),
        "neutralEq5": [float(x) for x in db.neutral_eq5],
        # Not in the format doc's example yet: web/src/rig/retargetPack.ts requires it (the spread
        # the browser divides both sides' geometry by, recognition.retrieval.metrics.geometry_scale).
        "geometryScale": [float(x) for x in pack_geometry_scale(db)],
        "labels": list(CANONICAL_LABELS),
        "labelSources": list(LABEL_SOURCES),
        "expressionFeature": feature,
        "alpha": float(alpha), "beta": float(beta), "alphaTuning": tuning,
        "featureDim": int(arrays["expression"].shape[1]), "entries": int(len(arrays["index"])),
        "binary": {"file": bin_path.name, "sha256": sha256(bin_path), "bytes": bin_path.stat().st_size, "arrays": listed},
        "networks": networks,
    }
    (out / f"{db.character}.pack.json").write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    return doc


def read_pack(json_path: Path) -> tuple[dict, dict[str, np.ndarray]]:
    """A pack as the browser reads it: the JSON and its arrays (offsets per the format doc)."""
    json_path = Path(json_path)
    doc = json.loads(json_path.read_text())
    if doc.get("format") != PACK_FORMAT or doc.get("version") != PACK_VERSION:
        raise ShipError(f"{json_path}: not a {PACK_FORMAT} version {PACK_VERSION} file")
    b = doc["binary"]
    raw = (json_path.parent / b["file"]).read_bytes()
    if len(raw) != b["bytes"] or hashlib.sha256(raw).hexdigest() != b["sha256"]:
        raise ShipError(f"{json_path.parent / b['file']}: size or sha256 differs from {json_path.name}; ship again ({COMMAND})")
    arrays, offset = {}, 0
    for a in b["arrays"]:
        dtype = np.dtype(DTYPES[a["dtype"]])
        n = int(np.prod(a["shape"]))
        arrays[a["name"]] = np.frombuffer(raw, dtype, n, offset).reshape(a["shape"])
        offset += n * dtype.itemsize
        offset += -offset % 4
    if offset != len(raw):
        raise ShipError(f"{json_path}: the arrays take {offset} bytes, the binary has {len(raw)}")
    return doc, arrays


# ---------------------------------------------------------------------------------------------
# The command


def _reads(db, nets) -> np.ndarray:
    """The character CNN's read (CANONICAL_LABELS index) of every entry, a batch of crops at a time."""
    return np.concatenate([nets.read_crops(db.crops(range(i, min(len(db), i + BATCH)))).argmax(1) for i in range(0, len(db), BATCH)])


def _accuracy(pred: np.ndarray, y: np.ndarray) -> float:
    m = y >= 0
    return round(float(np.mean(pred[m] == y[m])), 4) if m.any() else float("nan")


def ship(root: Path = DATABASE_DIR, out: Path = OUT_DIR, characters=SHIPPED, data_dir: Path | None = None,
         cache_dir: Path | None = None, feature: str = DEFAULT_EXPRESSION_FEATURE, log=print) -> dict:
    """Train or load the networks, export the ONNX, write every pack, the card and SHA256SUMS."""
    from .features import hcnn_outputs
    from .models import CNN_EPOCHS, HEAD_EPOCHS, applied_relabels, character_networks
    from .retarget_eval import choose_weights, tuning_heads

    if feature not in EXPRESSION_FEATURES:
        raise ShipError(f"expression feature {feature!r}: use one of {', '.join(EXPRESSION_FEATURES)}")
    root, out = Path(root), Path(out)
    cache_dir = root / "networks" if cache_dir is None else Path(cache_dir)
    names = database_names(root)
    missing = [c for c in characters if c not in names]
    if missing:
        raise ShipError(f"no expression database for {', '.join(missing)} in {root} (have: {', '.join(names) or 'none'}); "
                        f"make them with npm run characters:db -- --character all")
    dbs = {n: load_database(root / n) for n in names}
    relabels = applied_relabels(list(dbs.values()), data_dir=data_dir)
    log(f"databases: {', '.join(names)}; user relabels applied: {', '.join(f'{n} {len(relabels[n])}' for n in names)}")
    nets = character_networks([dbs[n] for n in names], seed=SEED, cache_dir=cache_dir, log=log, relabels=relabels)
    log(f"networks: shared {nets.keys['head']}, character CNN {nets.keys['cnn']}")

    out.mkdir(parents=True, exist_ok=True)
    features = {n: hcnn_outputs(dbs[n], log=log)[0] for n in names}
    every = np.concatenate([features[n] for n in names])
    onnx_path = out / ONNX_FILE
    export_head(nets, onnx_path, every)
    check = verify_onnx(nets, onnx_path, every)
    log(f"{ONNX_FILE}: onnxruntime vs torch max abs diff fc6 {check['onnxruntime_vs_torch_max_abs']['fc6']:.2e}, "
        f"probabilities {check['onnxruntime_vs_torch_max_abs']['probabilities']:.2e} on {len(every)} entries")
    fc6, probs = {}, {}
    for n in names:
        fc6[n], probs[n] = onnx_outputs(onnx_path, features[n])
    trained = {n: training_labels(dbs[n], relabels[n]) for n in names}
    training = {
        "databases": {n: dbs[n].manifest["key"] for n in names},
        "entries": {n: {"keyPoses": int((dbs[n].label_indices() >= 0).sum()), "userRelabels": len(relabels[n]),
                        "trainedOn": int((trained[n] >= 0).sum())} for n in names},
        "seed": SEED, "epochs": HEAD_EPOCHS, "network": nets.keys["head"],
        "accuracyOnTrainingEntries": {n: _accuracy(probs[n].argmax(1), trained[n]) for n in names},
    }
    side = write_sidecar(onnx_path, check, training)

    packs = {}
    for c in characters:
        db = dbs[c]
        heads = tuning_heads(c, dbs, seed=SEED, cache_dir=cache_dir, relabels=relabels, log=log)
        others = [dbs[n] for n in names if n != c]
        alpha, beta, tuning = choose_weights(others, nets, feature, seed=SEED, heads=heads, log=lambda s, c=c: log(f"{c}: {s}"))
        log(f"{c}: the character CNN reads {len(db)} entries")
        reads = _reads(db, nets)
        arrays = pack_arrays(db, fc6[c] if feature == "fc6" else probs[c], reads, relabels[c])
        doc = write_pack(out, db, arrays, alpha, beta, tuning, {"shared": nets.keys["head"], "characterCnn": nets.keys["cnn"]}, feature)
        counts = {s: int((arrays["labelSource"] == k).sum()) for k, s in enumerate(LABEL_SOURCES)}
        packs[c] = {"alpha": alpha, "beta": beta, "tuning": tuning, "entries": doc["entries"], "sources": counts,
                    "cnnOnTrainingEntries": _accuracy(reads, trained[c]), "bytes": doc["binary"]["bytes"]}
        log(f"{c}: {doc['entries']} entries, α {alpha}, β {beta}, labels {', '.join(f'{k} {v}' for k, v in counts.items())}, "
            f"{c}.pack.bin {doc['binary']['bytes']} bytes")

    (out / CARD_FILE).write_text(card_text(side, packs, names, CNN_EPOCHS, feature))
    written = sorted([ONNX_FILE, ONNX_FILE + ".json", CARD_FILE, *(f"{c}.pack.{x}" for c in characters for x in ("json", "bin"))])
    (out / SUMS_FILE).write_text("".join(f"{sha256(out / n)}  {n}\n" for n in written))
    stale = sorted(p.name for p in out.iterdir() if p.is_file() and p.name not in {*written, SUMS_FILE})
    if stale:
        log(f"warning: {out} also holds {', '.join(stale)}, not written by this run and not in {SUMS_FILE}; delete them")
    sizes = {n: (out / n).stat().st_size for n in [*written, SUMS_FILE]}
    for n, b in sizes.items():
        log(f"  {out / n}: {b} bytes")
    return {"packs": packs, "verification": check, "sizes": sizes, "networks": nets.keys}


def card_text(side: dict, packs: dict, names: list[str], cnn_epochs: int, feature: str = DEFAULT_EXPRESSION_FEATURE) -> str:
    t = side["training"]
    err = side["verification"]["onnxruntime_vs_torch_max_abs"]
    rows = "\n".join(
        f"| {c} | {p['entries']} | {p['alpha']} | {p['beta']} | {p['tuning'][str(p['alpha'])]:.3f} | {p['tuning']['0.0']:.3f} | {p['tuning']['1.0']:.3f} "
        f"| {p['sources']['construction']} | {p['sources']['network']} | {p['sources']['user']} |"
        for c, p in packs.items())
    trained = "\n".join(f"| {n} | `{t['databases'][n]}` | {t['entries'][n]['keyPoses']} | {t['entries'][n]['userRelabels']} "
                        f"| {t['accuracyOnTrainingEntries'][n]:.3f} | {packs[n]['cnnOnTrainingEntries']:.3f} |" if n in packs else
                        f"| {n} | `{t['databases'][n]}` | {t['entries'][n]['keyPoses']} | {t['entries'][n]['userRelabels']} "
                        f"| {t['accuracyOnTrainingEntries'][n]:.3f} | – |" for n in names)
    tools = ", ".join(f"{k} {v}" for k, v in side["tools"].items())
    return f"""# Model card: Mimic character retargeting (seed 001, DeepExpr)

Generated by `{COMMAND}`; do not edit by hand (edit `training/characters/ship.py` and rerun).
Layout of every file: docs/formats/retarget-pack.md.

## What it is
- `{ONNX_FILE}` ({side['bytes']} bytes): the shared expression network's fully connected layers,
  FC6 (256 → 64, ReLU) and FC7 (64 → 7), over the 256 `features` face-api's FaceExpressionNet
  already computes for every frame (its conv layers are kept as they are), with the input
  normalisation inside the graph. Outputs `fc6` (the feature human frames and character renders
  share) and `probabilities` (softmax over {', '.join(CANONICAL_LABELS)}).
- `<character>.pack.json` + `.pack.bin` for {', '.join(packs)}: every database entry's expression
  distribution through that network ({"its posterior over the seven expressions, compared with the performer's expression as the app decides it" if feature == "decision" else "FC6"}), its eq. 5 geometry relative to the character's neutral, its
  rig controls and its label, and DeepExpr's α, β: what the browser needs to pick, for a
  performer's frame, the entry that minimises φ = α · JS + β · geometric distance.

## How it was trained
- Data: the characters' expression databases (`npm run characters:db`, rendered by the project;
  no people's data): {', '.join(names)}. Trained on every key pose (labelled by construction) plus
  the user's relabels present when it was made; the random entries are otherwise unlabelled.
- Shared network: Adam on cross-entropy, {t['epochs']} epochs, seed {t['seed']}
  (training.characters.models, cached as `{t['network']}`). Character CNN (grey 64 px, from
  scratch, {cnn_epochs} epochs): labels the entries that have neither a construction label nor a
  relabel.
- α, β per character: retarget_eval.choose_weights, feature kind {feature}, on the *other* characters'
  key poses (each queried through a shared network trained without it), never on human faces;
  geometry compared in units of each database's spread (the pack's `geometryScale`).

| database | key | key poses | user relabels | shared network, accuracy on its training entries | character CNN, same |
|---|---|---|---|---|---|
{trained}

These accuracies are in-sample (the entries the networks trained on); held-out renders and
leave-one-character-out numbers: `python -m training.characters.train`.

## Packs

| character | entries | α | β | score at α | geometry only | expression only | labels by construction | by the network | by the user |
|---|---|---|---|---|---|---|---|---|---|
{rows}

Scores: the retrieval score (normalised average rank of the relevant key poses, lower is better)
between the other characters, as choose_weights measured it.

## Checks
- onnxruntime (CPU) against torch on all {side['verification']['inputs_checked']} database entries' features: max abs
  difference fc6 {err['fc6']:.2e}, probabilities {err['probabilities']:.2e} (tolerance {side['verification']['tolerance_abs']:g}).
- Tools: {tools}.

## Limitations
The networks saw stylised renders only: a human frame reaches FC6 through face-api's conv layers,
which were trained on human faces, but the FC layers never saw one. The character CNN's labels of
random entries are a network's reading, not ground truth; relabel them in the app to correct them.

## Licence
The project's own: trained by Mimic on its own renders. The input features come from face-api's
FaceExpressionNet (MIT; models/canonical/MODEL_CARD_face_expression.md).
"""


# ---------------------------------------------------------------------------------------------
# Browser test vectors


def _r9(v) -> float:
    return float(f"{float(v):.9g}")


def _rows(a: np.ndarray) -> list:
    return [[_r9(x) for x in row] for row in a]


def build_vectors(packs: Path = OUT_DIR, character: str = "pip", queries_from=("grumbold", "fennick"),
                  entries: int = VECTOR_ENTRIES, n_queries: int = VECTOR_QUERIES) -> dict:
    """The retrieval of a few other characters' entries in the first `entries` of `character`'s pack."""
    doc, arrays = read_pack(Path(packs) / f"{character}.pack.json")
    n = min(entries, doc["entries"])
    database = [{"index": int(arrays["index"][k]), "expression": [_r9(x) for x in arrays["expression"][k]], "geometry": [_r9(x) for x in arrays["geometry"][k]]}
                for k in range(n)]
    d_expr, d_geo = np.array([e["expression"] for e in database]), np.array([e["geometry"] for e in database])
    scale = np.array([_r9(x) for x in doc["geometryScale"]])
    alpha, beta = doc["alpha"], doc["beta"]
    # The pack's weights, and both terms at once whatever the pack chose (its α may be 0 or 1).
    weights = [(alpha, beta), (0.7, 0.3) if (alpha, beta) == (0.5, 0.5) else (0.5, 0.5)]

    def nearest(phi):
        order = np.argsort(phi, kind="stable")
        return ({"best": int(order[0]), "bestIndex": database[order[0]]["index"], "phi": _r9(phi[order[0]]), "distances": [_r9(x) for x in phi]},
                float(phi[order[1]] - phi[order[0]]))

    def run(q, a, b, name):
        qe, qg = np.array(q["expression"]), np.array(q["geometry"])
        plain, m1 = nearest(deepexpr_distances(qe, qg, d_expr, d_geo, a, b))
        scaled, m2 = nearest(deepexpr_distances(qe, scaled_geometry(qg, scale), d_expr, scaled_geometry(d_geo, scale), a, b))
        return {"name": name, "query": q, "alpha": a, "beta": b, "expect": plain, "expectScaled": scaled}, min(m1, m2)

    rng = np.random.default_rng(0)
    wanted = [CANONICAL_LABELS.index(x) for x in ("joy", "surprise", "anger", "sadness", "fear", "disgust", "neutral")]
    sources = {c: read_pack(Path(packs) / f"{c}.pack.json")[1] for c in queries_from}
    cases = []
    for k in range(n_queries):
        c = queries_from[k % len(queries_from)]
        src = sources[c]
        pool = np.flatnonzero(src["label"] == wanted[k % len(wanted)])
        for pos in rng.permutation(pool if len(pool) else np.arange(len(src["index"]))):
            q = {"expression": [_r9(x) for x in src["expression"][pos]], "geometry": [_r9(x) for x in src["geometry"][pos]]}
            name = f"{c} entry {int(src['index'][pos])} ({CANONICAL_LABELS[int(src['label'][pos])]})"
            runs = [run(q, a, b, f"{name}, α {a}, β {b}") for a, b in weights]
            if min(margin for _, margin in runs) > 1e-6:  # an unambiguous best entry
                break
        cases += [case for case, _ in runs]
    first = cases[0]["query"]
    for a, b, what in ((0.0, 1.0, "geometry only"), (1.0, 0.0, "expression only")):
        if (a, b) not in weights:
            cases.append(run(first, a, b, f"{cases[0]['name'].split(', α')[0]}, {what}")[0])
    return {"format": VECTORS_FORMAT, "version": VECTORS_VERSION, "generator": VECTORS_GENERATOR, "tolerance": VECTORS_TOLERANCE,
            "pack": {"character": character, "binarySha256": doc["binary"]["sha256"], "entries": n, "alpha": alpha, "beta": beta,
                     "geometryScale": [float(x) for x in scale]},
            "database": database, "cases": cases}


def vectors_main(argv: list[str] | None) -> int:
    from recognition.vectors_file import vectors_main as run

    try:
        return run(argv, generator=VECTORS_GENERATOR, output=VECTORS_FILE, build=build_vectors, description="tests/vectors/retarget.v1.json from the shipped packs")
    except (ShipError, OSError) as e:
        print(f"training.characters.ship vectors: {e}; ship the packs first ({COMMAND})", file=sys.stderr)
        return 2


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["vectors"]:
        return vectors_main(argv[1:])
    p = argparse.ArgumentParser(prog="python -m training.characters.ship", description=__doc__.split("\n\n")[0])
    p.add_argument("--root", type=Path, default=DATABASE_DIR, help="folder of the expression databases (default .cache/characters)")
    p.add_argument("--out", type=Path, default=OUT_DIR, help="folder to write (default models/characters)")
    p.add_argument("--characters", default=",".join(SHIPPED), help=f"characters to ship (default {','.join(SHIPPED)})")
    p.add_argument("--data-dir", type=Path, default=None, help="data folder holding the user's relabels (default: MIMIC_DATA_DIR or data)")
    p.add_argument("--expression-feature", choices=EXPRESSION_FEATURES, default=DEFAULT_EXPRESSION_FEATURE,
                   help="decision: the app's expression against each entry's posterior (default); fc6: the seed's shared FC6 on both sides")
    a = p.parse_args(argv)
    started = time.time()
    try:
        ship(a.root, a.out, [c for c in a.characters.split(",") if c], a.data_dir, feature=a.expression_feature, log=lambda s: print(s, flush=True))
    except (ShipError, DatabaseError, LabelsError, RetargetEvalError) as e:
        print(f"training.characters.ship: {e}", file=sys.stderr)
        return 2
    print(f"done in {time.time() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
