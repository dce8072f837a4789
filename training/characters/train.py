"""Train and measure seed 001's character networks on the rendered databases (issue item 5).

    python -m training.characters.train [--characters pip,grumbold,fennick,fox] [--seed 0]
        [--head-epochs 60] [--cnn-epochs 10] [--json runs/characters/report.json]

(after `npm run characters:db`). For the shared network (SharedHead over face-api's kept conv
layers) and the character CNN it reports, on the key poses (labelled by construction):
  * held-out renders: trained on 80 % of every character's key poses, accuracy on each
    character's other 20 %;
  * leave one character out: trained on the other characters, accuracy on the one left out;
and, as the baseline the seed starts from, face-api's own classifier read on the characters.
Every normalisation is fitted on the training part of its split only.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from recognition.canonical.labels import CANONICAL_LABELS

from .database import DATABASE_DIR, DatabaseError, database_names, load_database
from .features import hcnn_outputs

FACEAPI_LABELS = ("neutral", "joy", "sadness", "anger", "fear", "disgust", "surprise")
HELD_OUT_SHARE = 0.2


def _accuracy(pred: np.ndarray, y: np.ndarray) -> float:
    return float(np.mean(pred == y)) if len(y) else float("nan")


def _per_class(pred: np.ndarray, y: np.ndarray) -> dict:
    return {CANONICAL_LABELS[c]: round(_accuracy(pred[y == c], y[y == c]), 4) for c in range(len(CANONICAL_LABELS)) if np.any(y == c)}


class CharacterData:
    """One character's key poses: labels, face-api features, CCNN inputs."""

    def __init__(self, db, log):
        from .networks import ccnn_inputs

        self.name = db.character
        labels = db.label_indices()
        self.key = np.flatnonzero(labels >= 0)
        self.y = labels[self.key]
        features, probs = hcnn_outputs(db, log=log)
        self.features = features[self.key]
        faceapi = np.array([CANONICAL_LABELS.index(FACEAPI_LABELS[i]) for i in probs[self.key].argmax(1)])
        self.faceapi_accuracy = _accuracy(faceapi, self.y)
        self.images = ccnn_inputs(db.crops(self.key))


def _fit_head(x, y, epochs, seed, log, batch):
    from .networks import SharedHead, train_classifier

    mean = x.mean(0)
    std = x.std(0) + 1e-6
    head = SharedHead()
    train_classifier(head, (x - mean) / std, y, epochs=epochs, seed=seed, batch=batch, log=log)
    return head, mean, std


def _head_predict(fit, x):
    from .networks import predict

    head, mean, std = fit
    return predict(head, (x - mean) / std)[0].argmax(1)


def _fit_cnn(x, y, epochs, seed, log, batch):
    from .networks import CharacterCNN, train_classifier

    return train_classifier(CharacterCNN(), x, y, epochs=epochs, seed=seed, batch=batch, log=log)


def _cnn_predict(model, x):
    from .networks import predict

    return predict(model, x)[0].argmax(1)


def run(characters: list[str], seed: int = 0, head_epochs: int = 60, cnn_epochs: int = 10, root: Path = DATABASE_DIR, batch: int = 128, log=print) -> dict:
    started = time.time()
    data = [CharacterData(load_database(root / c), log) for c in characters]
    rng = np.random.default_rng(seed)
    splits = {}
    for d in data:
        order = rng.permutation(len(d.y))
        cut = int(round(len(order) * HELD_OUT_SHARE))
        splits[d.name] = (order[cut:], order[:cut])
    report: dict = {
        "characters": characters,
        "seed": seed,
        "key_poses": {d.name: int(len(d.y)) for d in data},
        "faceapi_on_characters": {d.name: round(d.faceapi_accuracy, 4) for d in data},
        "held_out_renders": {},
        "leave_one_character_out": {},
    }
    nets = {"shared": (lambda d, idx: d.features[idx], _fit_head, _head_predict, head_epochs),
            "character_cnn": (lambda d, idx: d.images[idx], _fit_cnn, _cnn_predict, cnn_epochs)}
    for net, (inputs, fit, predict, epochs) in nets.items():
        log(f"{net}: held-out renders (train on {1 - HELD_OUT_SHARE:.0%} of every character)")
        x = np.concatenate([inputs(d, splits[d.name][0]) for d in data])
        y = np.concatenate([d.y[splits[d.name][0]] for d in data])
        model = fit(x, y, epochs, seed, log, batch)
        report["held_out_renders"][net] = {}
        for d in data:
            test = splits[d.name][1]
            pred = predict(model, inputs(d, test))
            report["held_out_renders"][net][d.name] = {"accuracy": round(_accuracy(pred, d.y[test]), 4), "per_class": _per_class(pred, d.y[test])}
        report["leave_one_character_out"][net] = {}
        for left in data:
            others = [d for d in data if d is not left]
            if not others:
                continue
            log(f"{net}: leave {left.name} out")
            x = np.concatenate([inputs(d, np.arange(len(d.y))) for d in others])
            y = np.concatenate([d.y for d in others])
            model = fit(x, y, epochs, seed, log, batch)
            pred = predict(model, inputs(left, np.arange(len(left.y))))
            report["leave_one_character_out"][net][left.name] = {"accuracy": round(_accuracy(pred, left.y), 4), "per_class": _per_class(pred, left.y)}
    report["seconds"] = round(time.time() - started, 1)
    return report


def print_report(r: dict, out=sys.stdout) -> None:
    chars = r["characters"]
    w = max(len(c) for c in chars) + 2
    print(f"\naccuracy on key poses (chance {1 / len(CANONICAL_LABELS):.2f})", file=out)
    print("network".ljust(34) + "".join(c.rjust(w) for c in chars), file=out)
    print("face-api (human network) as is".ljust(34) + "".join(f"{r['faceapi_on_characters'][c]:.3f}".rjust(w) for c in chars), file=out)
    for net in r["held_out_renders"]:
        print(f"{net}, held-out renders".ljust(34) + "".join(f"{r['held_out_renders'][net][c]['accuracy']:.3f}".rjust(w) for c in chars), file=out)
        loco = r["leave_one_character_out"].get(net, {})
        print(f"{net}, character left out".ljust(34) + "".join((f"{loco[c]['accuracy']:.3f}" if c in loco else "-").rjust(w) for c in chars), file=out)
    print(f"({r['seconds']} s)", file=out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m training.characters.train", description=__doc__.split("\n\n")[0])
    p.add_argument("--characters", default=None, help="comma list (default: every database in --databases)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--head-epochs", type=int, default=60)
    p.add_argument("--cnn-epochs", type=int, default=10)
    p.add_argument("--json", type=Path, default=None)
    p.add_argument("--databases", type=Path, default=DATABASE_DIR, help="folder holding <character>/database.json")
    a = p.parse_args(argv)
    chars = [c for c in a.characters.split(",") if c] if a.characters else database_names(a.databases)
    if not chars:
        print(f"training.characters.train: no expression database in {a.databases}; make them with npm run characters:db", file=sys.stderr)
        return 2
    try:
        report = run(chars, seed=a.seed, head_epochs=a.head_epochs, cnn_epochs=a.cnn_epochs, root=a.databases)
    except DatabaseError as e:
        print(f"training.characters.train: {e}", file=sys.stderr)
        return 2
    print_report(report)
    if a.json:
        a.json.parent.mkdir(parents=True, exist_ok=True)
        a.json.write_text(json.dumps(report, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
