"""Which canonical network an evaluation runs: ``--canonical faceapi|fer|PATH.onnx``.

The two built-in networks are the app's (models/canonical); a PATH is a user-trained network as
``python -m training.cnn.export CKPT --out m.onnx --install`` leaves it in the data folder:
``canonical-models/<id>.onnx`` with its sidecar ``<id>.onnx.json`` next to it, checked as the server
checks it before GET /api/canonical-models lists it (server.canonical_models: a valid sidecar, the
file's sha256, labels covering the seven canonical expressions). The batch page then feeds it as the
app feeds a listed model (web/src/canonical/modelInfo.ts userModelInfo), which refuses, with the
app's own message, a sidecar whose input the app cannot cut.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from recognition.canonical.labels import CANONICAL_LABELS, canonical_name

__all__ = ["NetworkError", "Network", "BUILT_IN", "DEFAULT_NETWORK", "COMPARED", "resolve_network"]


class NetworkError(ValueError):
    """A --canonical value that names no usable network; the message says what to do."""


@dataclass(frozen=True)
class Network:
    """One canonical network as the evaluation uses it."""

    key: str  # file-name safe: 'faceapi', 'fer' or 'user-<sha256[:12]>'
    name: str  # what reports show
    browser_id: str  # the id analysis records carry (CanonicalModelInfo.id)
    path: Path | None = None  # user models only
    sha256: str | None = None
    listing: dict[str, Any] | None = None  # user models: the entry GET /api/canonical-models would give

    def plan(self) -> str | dict[str, Any]:
        """How the analyze command is told to run it (batch.html ?canonical=)."""
        if self.path is None:
            return self.browser_id
        return {"onnx": str(self.path), "sha256": self.sha256, "model": self.listing}


BUILT_IN: dict[str, Network] = {
    "faceapi": Network("faceapi", "face-api", "face-expression"),
    "fer": Network("fer", "fer", "fer"),
}
_ALIASES = {"faceapi": "faceapi", "face-api": "faceapi", "face-expression": "faceapi", "fer": "fer"}
#: The network the app uses by default.
DEFAULT_NETWORK = "faceapi"
#: What --compare-canonical puts side by side (plus a PATH when --canonical names one).
COMPARED = ("faceapi", "fer")
_HOW = "use faceapi (the app's default), fer, or the .onnx file of a model `python -m training.cnn.export --install` wrote"


def resolve_network(spec: str) -> Network:
    """A --canonical value → its network; NetworkError says what is wrong and what to use."""
    text = spec.strip()
    if text.lower() in _ALIASES:
        return BUILT_IN[_ALIASES[text.lower()]]
    path = Path(text).expanduser()
    if path.suffix.lower() != ".onnx" and not path.exists():
        raise NetworkError(f"unknown canonical network {spec!r}: {_HOW}")
    return _user_network(path)


def _user_network(path: Path) -> Network:
    if not path.is_file():
        raise NetworkError(f"--canonical {path}: no such file; {_HOW}")
    if path.suffix.lower() != ".onnx":
        raise NetworkError(f"--canonical {path}: not an .onnx model; {_HOW}")
    side_path = path.with_name(path.name + ".json")
    if not side_path.is_file():
        raise NetworkError(f"--canonical {path}: no sidecar {side_path.name} next to it, so nothing says how to feed it; "
                           "export it with python -m training.cnn.export CKPT --out m.onnx --install and pass the installed file")
    # The app's own sidecar model, so the eval accepts exactly what the app lists.
    from pydantic import ValidationError

    from common.model_install import CanonicalModelSidecar

    try:
        side = CanonicalModelSidecar.model_validate(json.loads(side_path.read_text()))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise NetworkError(f"--canonical {path}: the sidecar {side_path.name} is not readable JSON ({exc})") from None
    except ValidationError as exc:
        wrong = "; ".join(f"{'.'.join(str(p) for p in e['loc']) or 'sidecar'}: {e['msg']}" for e in exc.errors()[:3])
        raise NetworkError(f"--canonical {path}: the sidecar {side_path.name} is invalid ({wrong}); re-export the model") from None
    with path.open("rb") as f:
        digest = hashlib.file_digest(f, "sha256").hexdigest()
    if digest != side.sha256:
        raise NetworkError(f"--canonical {path}: its sha256 differs from its sidecar's, so the file changed or is damaged; re-export it")
    missing = [c for c in CANONICAL_LABELS if c not in {canonical_name(lab) for lab in side.labels}]
    if missing:
        raise NetworkError(f"--canonical {path}: its labels ({', '.join(side.labels)}) lack {', '.join(missing)}; "
                           "a canonical network must give all seven")
    listing = {
        "id": side.id, "name": side.name, "labels": list(side.labels), "url": "/__batch/canonical-model.onnx",
        "input": side.input.model_dump(), "outputName": side.output,
    }
    return Network(f"user-{digest[:12]}", side.name, side.id, path.resolve(), digest, listing)
