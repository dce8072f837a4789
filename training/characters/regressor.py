"""Rig regression (seed 002 §3.2–3.3, issue 14 items 1–2): a network per character from a human
frame to the character's rig parameters, trained on the parameters perceptual retrieval picks.

Training pairs (§3.2): every analysed frame of the performers' recordings, paired with the controls
of the database entry retrieval chooses for it — the 30 entries nearest by Jensen–Shannon distance
of the expression feature, then the nearest of those by normalised geometric distance — among the
entries the app retrieves from (key poses and the user's relabels, rig/retarget.ts).

The *light* variant (this module) reads what the tracking worker already has each frame, no image:
retrieval's own inputs — the query geometry (eq. 5 from the landmarks, relative to the performer's
neutral, in units of the database's spread: 10 values) and the decided expression over the seven
canonical expressions (7) — 17 inputs, two hidden layers of 64 (ReLU), a sigmoid per control. Input
standardisation is folded into the first layer, so what ships is three dense layers.

The 52 blendshape scores were an input at first and are not: on a take of a performer it never saw
(the astronaut's canonical calibration take, held out from training; not the clips eval:retarget
scores) they made the error worse than a constant guess (pip 0.058 against 0.063, against 0.027
without them; `python -m training.characters.train_regressor` reports the held-out error) — the
scores are the performer's own, the eq. 5 ratios are normalised by her neutral. The blendshapes
still reach the character: regressed mode takes the geometric mapping's value where it is larger
(rig/retarget.ts, retargetControls.ts).

What ships per character (docs/formats/rig-regressor.md): ``<character>.regressor.json`` (inputs,
layers, training report) + ``.regressor.bin`` (float32 weights) for the browser's forward pass
(web/src/rig/regressor.ts, pinned to :func:`forward` on tests/vectors/regressor.v1.json), and
``.regressor.onnx`` of the same network for other runtimes (checked against torch at export).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from recognition.canonical.labels import CANONICAL_LABELS
from recognition.retrieval.metrics import canonical_distribution, geometric_distances, js_distances, relative_geometry, scaled_geometry

FORMAT = "mimic.rig-regressor"
VERSION = 1
#: §3.2: candidates by expression before the geometric pick.
EXPRESSION_CANDIDATES = 30
HIDDEN = (64, 64)
#: Frames averaged into a recording's neutral when it has no neutral rows: the app's automatic
#: neutral (rig/retarget.ts AUTO_NEUTRAL_FRAMES), the performer at rest as a take starts.
AUTO_NEUTRAL_FRAMES = 10
#: Label sources the app retrieves from (retarget-pack.md labelSources: construction, network, user).
TRUSTED_SOURCES = (0, 2)
#: A uniform expression stands in when no expression was decided (network off, first frames).
UNKNOWN_EXPRESSION = np.full(len(CANONICAL_LABELS), 1 / len(CANONICAL_LABELS))
#: Share of training frames shown with the unknown expression, so the network still follows
#: geometry and blendshapes when the decision is missing.
EXPRESSION_DROPOUT = 0.1


class RegressorError(ValueError):
    pass


@dataclass
class Frames:
    """Human frames of one or more recordings, as the retrieval query sees them."""

    geometry: np.ndarray  # N × 10, relative to the recording's neutral (not yet scaled)
    expression: np.ndarray  # N × 7, the decided expression (UNKNOWN_EXPRESSION where none)
    source: list[str]  # media path per frame
    times_ms: np.ndarray

    def __len__(self) -> int:
        return len(self.geometry)

    @staticmethod
    def concat(parts: Sequence["Frames"]) -> "Frames":
        return Frames(np.concatenate([p.geometry for p in parts]), np.concatenate([p.expression for p in parts]),
                      [s for p in parts for s in p.source], np.concatenate([p.times_ms for p in parts]))


def recording_frames(analysis_path: Path, media: str) -> Frames:
    """Every frame with a face and eq. 5 of one analysed recording: its geometry relative to the
    mean of its first AUTO_NEUTRAL_FRAMES such frames and its decided expression (the canonical
    network through the app's decision, recognition.evaluation.canonical)."""
    from recognition.evaluation import canonical as rec

    records = [json.loads(line) for line in Path(analysis_path).read_text().splitlines() if line.strip()]
    probs = []
    for x in records:
        c = x.get("canonical")
        probs.append(None if not c or x.get("faceCount", 0) < 1 else np.asarray(c["probabilities"], np.float64))
    decided = rec.canonical_video_expressions(probs)
    keep, eq5, expr, times = [], [], [], []
    for i, x in enumerate(records):
        f = x.get("features") or {}
        if x.get("faceCount", 0) < 1 or f.get("eq5") is None:
            continue
        values = np.asarray(f["eq5"], np.float64)
        if not np.isfinite(values).all():
            continue
        keep.append(i)
        eq5.append(values)
        e = decided[i]
        expr.append(UNKNOWN_EXPRESSION if e is None or e.posterior is None else canonical_distribution(e.labels, e.posterior))
        times.append(float(x["timestampMs"]))
    if len(keep) <= AUTO_NEUTRAL_FRAMES:
        raise RegressorError(f"{media}: only {len(keep)} frames with a face; a recording needs more than {AUTO_NEUTRAL_FRAMES}")
    eq5 = np.stack(eq5)
    neutral = eq5[:AUTO_NEUTRAL_FRAMES].mean(0)
    return Frames(np.stack([relative_geometry(v, neutral) for v in eq5]), np.stack(expr), [media] * len(keep), np.asarray(times))


@dataclass
class PackView:
    """What retrieval reads of a character's pack (training.characters.ship.read_pack)."""

    character: str
    control_names: list[str]
    scale: np.ndarray
    expression: np.ndarray  # trusted entries × 7
    scaled: np.ndarray  # trusted entries × 10, in units of the database's spread
    controls: np.ndarray  # trusted entries × C, in [0, 1]
    key: str

    @staticmethod
    def load(json_path: Path) -> "PackView":
        from .ship import read_pack

        doc, a = read_pack(json_path)
        if doc.get("expressionFeature") != "decision":
            raise RegressorError(f"{json_path}: the regressor trains on 'decision' packs (this one compares {doc.get('expressionFeature')})")
        trusted = np.isin(a["labelSource"], TRUSTED_SOURCES)
        scale = np.asarray(doc["geometryScale"], np.float64)
        return PackView(doc["character"], list(doc["controlNames"]), scale, a["expression"][trusted].astype(np.float64),
                        scaled_geometry(a["geometry"][trusted].astype(np.float64), scale),
                        a["controls"][trusted].astype(np.float64) / 255, doc["binary"]["sha256"])


def retrieval_targets(pack: PackView, frames: Frames, k: int = EXPRESSION_CANDIDATES) -> tuple[np.ndarray, np.ndarray]:
    """(controls, entry) per frame: §3.2's pick — the k nearest by JS distance, then the nearest by
    geometric distance among them."""
    controls = np.empty((len(frames), len(pack.control_names)))
    entries = np.empty(len(frames), np.int64)
    query = scaled_geometry(frames.geometry, pack.scale)
    k = min(k, len(pack.expression))
    for i in range(len(frames)):
        js = js_distances(frames.expression[i], pack.expression)
        near = np.argpartition(js, k - 1)[:k]
        geo = geometric_distances(query[i], pack.scaled[near])
        entries[i] = near[int(np.argmin(geo))]
        controls[i] = pack.controls[entries[i]]
    return controls, entries


def inputs(pack: PackView, frames: Frames) -> np.ndarray:
    """The light regressor's 17 inputs per frame: scaled geometry, expression."""
    return np.concatenate([scaled_geometry(frames.geometry, pack.scale), frames.expression], axis=1)


# ---------------------------------------------------------------------------------------------
# The network


def forward(layers: list[tuple[np.ndarray, np.ndarray]], x: np.ndarray) -> np.ndarray:
    """The shipped network in numpy (the reference of web/src/rig/regressor.ts): ReLU between
    dense layers, a sigmoid at the end; float32 throughout, as the browser computes."""
    h = np.asarray(x, np.float32)
    for i, (w, b) in enumerate(layers):
        h = h @ w.T.astype(np.float32) + b.astype(np.float32)
        h = np.maximum(h, 0, dtype=np.float32) if i < len(layers) - 1 else (1 / (1 + np.exp(-h))).astype(np.float32)
    return h


@dataclass
class Trained:
    layers: list[tuple[np.ndarray, np.ndarray]]  # standardisation folded into the first
    epochs: int
    train_mae: float


def train(x: np.ndarray, y: np.ndarray, seed: int = 0, epochs: int = 150, log=print) -> Trained:
    """Fit the MLP (MSE, Adam, full batches of 512) and fold the input standardisation in."""
    import torch
    from torch import nn

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    mean, std = x.mean(0), np.maximum(x.std(0), 1e-6)
    dims = [x.shape[1], *HIDDEN, y.shape[1]]
    mods: list[nn.Module] = []
    for i in range(len(dims) - 1):
        mods.append(nn.Linear(dims[i], dims[i + 1]))
        if i < len(dims) - 2:
            mods.append(nn.ReLU())
    net = nn.Sequential(*mods)
    opt = torch.optim.Adam(net.parameters(), lr=3e-3, weight_decay=1e-5)
    xs = torch.tensor((x - mean) / std, dtype=torch.float32)
    ys = torch.tensor(y, dtype=torch.float32)
    unknown = torch.tensor((np.tile(UNKNOWN_EXPRESSION, (1, 1)) - mean[10:17]) / std[10:17], dtype=torch.float32)
    n = len(xs)
    for epoch in range(epochs):
        order = rng.permutation(n)
        for s in range(0, n, 512):
            idx = torch.tensor(order[s:s + 512])
            xb = xs[idx].clone()
            drop = torch.rand(len(idx)) < EXPRESSION_DROPOUT
            xb[drop, 10:17] = unknown
            loss = nn.functional.mse_loss(torch.sigmoid(net(xb)), ys[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
        if log and (epoch + 1) % 100 == 0:
            log(f"  epoch {epoch + 1}/{epochs}: mse {float(loss):.5f}")
    linears = [m for m in net if isinstance(m, nn.Linear)]
    layers = [(m.weight.detach().numpy().astype(np.float64), m.bias.detach().numpy().astype(np.float64)) for m in linears]
    w0, b0 = layers[0]
    layers[0] = (w0 / std, b0 - (w0 / std) @ mean)
    layers = [(w.astype(np.float32), b.astype(np.float32)) for w, b in layers]
    mae = float(np.abs(forward(layers, x) - y).mean())
    return Trained(layers, epochs, mae)


def export_onnx(layers: list[tuple[np.ndarray, np.ndarray]], path: Path) -> float:
    """The same network as ONNX (input "features" N × 17, output "controls"); returns the largest
    difference between onnxruntime and :func:`forward` on random inputs."""
    import onnxruntime as ort
    import torch
    from torch import nn

    mods: list[nn.Module] = []
    for i, (w, b) in enumerate(layers):
        lin = nn.Linear(w.shape[1], w.shape[0])
        with torch.no_grad():
            lin.weight.copy_(torch.tensor(w))
            lin.bias.copy_(torch.tensor(b))
        mods.append(lin)
        mods.append(nn.ReLU() if i < len(layers) - 1 else nn.Sigmoid())
    net = nn.Sequential(*mods).eval()
    example = torch.zeros(1, layers[0][0].shape[1])
    torch.onnx.export(net, (example,), str(path), input_names=["features"], output_names=["controls"],
                      dynamic_axes={"features": {0: "n"}, "controls": {0: "n"}}, opset_version=17, dynamo=False)
    probe = np.random.default_rng(0).normal(0, 1, (64, layers[0][0].shape[1])).astype(np.float32)
    got = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"]).run(None, {"features": probe})[0]
    return float(np.abs(got - forward(layers, probe)).max())


def write_regressor(out: Path, pack: PackView, trained: Trained, report: dict) -> dict:
    """<character>.regressor.bin (each layer's weights, out × in row-major, then its bias) and .json."""
    blob = b"".join(np.ascontiguousarray(w, "<f4").tobytes() + np.ascontiguousarray(b, "<f4").tobytes() for w, b in trained.layers)
    bin_path = out / f"{pack.character}.regressor.bin"
    bin_path.write_bytes(blob)
    doc = {
        "format": FORMAT, "version": VERSION, "character": pack.character, "variant": "light",
        "controlNames": pack.control_names,
        "inputs": {
            "geometry": "eq. 5 relative to the performer's neutral, divided by the pack's geometryScale (10)",
            "expression": list(CANONICAL_LABELS),
        },
        "inputDim": int(trained.layers[0][0].shape[1]),
        "layers": [{"in": int(w.shape[1]), "out": int(w.shape[0]), "activation": "relu" if i < len(trained.layers) - 1 else "sigmoid"}
                   for i, (w, _) in enumerate(trained.layers)],
        # The pack whose entries and geometry scale it was trained against: the browser refuses the
        # regressor beside any other pack (a re-shipped database changes the targets).
        "pack": {"file": f"{pack.character}.pack.json", "binarySha256": pack.key},
        "binary": {"file": bin_path.name, "sha256": hashlib.sha256(blob).hexdigest(), "bytes": len(blob)},
        "training": report,
    }
    (out / f"{pack.character}.regressor.json").write_text(json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    return doc


def read_regressor(json_path: Path) -> tuple[dict, list[tuple[np.ndarray, np.ndarray]]]:
    json_path = Path(json_path)
    doc = json.loads(json_path.read_text())
    if doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise RegressorError(f"{json_path}: not a {FORMAT} version {VERSION} file")
    raw = (json_path.parent / doc["binary"]["file"]).read_bytes()
    if hashlib.sha256(raw).hexdigest() != doc["binary"]["sha256"]:
        raise RegressorError(f"{json_path}: its binary's sha256 differs; train the regressor again")
    layers, offset = [], 0
    for layer in doc["layers"]:
        n_w, n_b = layer["in"] * layer["out"], layer["out"]
        w = np.frombuffer(raw, "<f4", n_w, offset).reshape(layer["out"], layer["in"])
        offset += 4 * n_w
        b = np.frombuffer(raw, "<f4", n_b, offset)
        offset += 4 * n_b
        layers.append((w, b))
    if offset != len(raw):
        raise RegressorError(f"{json_path}: the layers take {offset} bytes, the binary has {len(raw)}")
    return doc, layers
