"""tests/vectors/regressor.v1.json: the light rig regressor's input assembly and forward pass
(training/characters/regressor.py), which web/src/rig/regressor.ts must reproduce.

A small seeded network (not a shipped one, so retraining never changes the vectors) in the shipped
format, and frames from raw eq. 5 + neutral + the pack's scale and an expression (or none) to the
17 inputs and the controls.

    python -m training.characters.regressor_vectors          # write
    python -m training.characters.regressor_vectors --check  # exit 1 if the file differs
"""

from __future__ import annotations

import base64
import sys

import numpy as np

from recognition.canonical.labels import CANONICAL_LABELS
from recognition.retrieval.metrics import relative_geometry

from .database import ROOT
from .regressor import FORMAT, UNKNOWN_EXPRESSION, VERSION, Frames, PackView, forward, inputs

OUTPUT = ROOT / "tests" / "vectors" / "regressor.v1.json"
GENERATOR = "python -m training.characters.regressor_vectors"
CONTROLS = ["jawDrop", "grinL", "grinR", "browAngryL", "browAngryR"]


def _r(v) -> float:
    return float(f"{float(v):.9g}")


def build_vectors() -> dict:
    rng = np.random.default_rng(20261225)
    dims = [10 + len(CANONICAL_LABELS), 16, 12, len(CONTROLS)]
    layers = [(rng.normal(0, 1 / np.sqrt(dims[i]), (dims[i + 1], dims[i])).astype(np.float32), rng.normal(0, 0.3, dims[i + 1]).astype(np.float32))
              for i in range(len(dims) - 1)]
    blob = b"".join(w.astype("<f4").tobytes() + b.astype("<f4").tobytes() for w, b in layers)
    scale = rng.uniform(0.05, 1.0, 10)
    pack = PackView("vector-character", CONTROLS, scale, np.zeros((1, 7)), np.zeros((1, 10)), np.zeros((1, len(CONTROLS))), "0" * 64)
    neutral = rng.uniform(0.5, 20, 10)
    cases = []
    for k in range(6):
        eq5 = neutral * (1 + rng.normal(0, 0.15, 10))
        expression = None if k == 2 else rng.dirichlet(np.ones(7))
        frames = Frames(relative_geometry(eq5, neutral)[None], (UNKNOWN_EXPRESSION if expression is None else expression)[None], ["v"], np.zeros(1))
        x = inputs(pack, frames).astype(np.float32)
        cases.append({"eq5": [_r(v) for v in eq5], "neutral": [_r(v) for v in neutral],
                      "expression": None if expression is None else [_r(v) for v in expression], "inputs": [_r(v) for v in x[0]],
                      "controls": [_r(v) for v in forward(layers, x)[0]]})
    meta = {
        "format": FORMAT, "version": VERSION, "character": pack.character, "variant": "light", "controlNames": CONTROLS,
        "inputs": {"geometry": "eq. 5 relative to the neutral, divided by geometryScale", "expression": list(CANONICAL_LABELS)},
        "inputDim": dims[0],
        "layers": [{"in": dims[i], "out": dims[i + 1], "activation": "relu" if i < len(dims) - 2 else "sigmoid"} for i in range(len(dims) - 1)],
        "pack": {"file": "vector-character.pack.json", "binarySha256": pack.key},
        "binary": {"file": "vector-character.regressor.bin", "sha256": "", "bytes": len(blob)},
    }
    return {"format": "mimic.vectors.rig-regressor", "version": 1, "generator": GENERATOR, "meta": meta,
            "geometryScale": [_r(v) for v in scale], "weightsBase64": base64.b64encode(blob).decode(), "cases": cases}


def render(doc: dict) -> str:
    import json

    return json.dumps(doc, indent=1) + "\n"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    text = render(build_vectors())
    if "--check" in argv:
        if not OUTPUT.exists() or OUTPUT.read_text() != text:
            print(f"{OUTPUT} is out of date: run {GENERATOR}", file=sys.stderr)
            return 1
        return 0
    OUTPUT.write_text(text)
    print(OUTPUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
