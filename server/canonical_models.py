"""User-trained canonical-expression networks in the data folder: what the settings list offers.

Layout under ``data_dir``::

    canonical-models/<id>.onnx        the network (python -m training.cnn.export --install)
    canonical-models/<id>.onnx.json   its sidecar (CanonicalModelSidecar)

The sidecar says how the app feeds the network (input tensor, crop, label order); the listing
checks it and the file's sha256, and reports every file it cannot offer with the reason, so a bad
file never hides the good ones or stops the server.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from server.storage import atomic_write, dumps

CANONICAL_MODELS_DIR = "canonical-models"
SIDECAR_FORMAT = "mimic.canonical-model"
ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"
_ID = re.compile(ID_PATTERN)


class CanonicalInput(BaseModel):
    """The network's input tensor and the crop it is fed."""

    name: str
    shape: list[int | str] = Field(description="e.g. ['batch', 1, 100, 100]")
    layout: Literal["NCHW", "NHWC"]
    range: str = Field(description="e.g. 'grey / 255'")
    crop: str = Field(description="'aligned': the recogniser's 100 x 100 eye-aligned grey crop")


class CanonicalModelSidecar(BaseModel):
    """`<id>.onnx.json`, written next to the network by ``training.cnn.export --install``."""

    model_config = ConfigDict(extra="allow")

    format: Literal["mimic.canonical-model"]
    version: Literal[1]
    id: str = Field(pattern=ID_PATTERN)
    name: str = Field(min_length=1, max_length=120)
    file: str
    sha256: str = Field(pattern=r"^[0-9a-f]{64}$")
    labels: list[str] = Field(min_length=2, max_length=32)
    input: CanonicalInput
    output: str = Field(description="name of the probabilities output")


class CanonicalModelProblem(BaseModel):
    """A file in the folder that cannot be offered, and why."""

    file: str
    message: str


def models_dir(data_dir: Path) -> Path:
    return data_dir / CANONICAL_MODELS_DIR


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def list_models(data_dir: Path) -> tuple[list[CanonicalModelSidecar], list[CanonicalModelProblem]]:
    """Every usable model (by name), and a problem for every sidecar or network file that is not."""
    folder = models_dir(data_dir)
    if not folder.is_dir():
        return [], []
    models, problems = [], []
    sidecars = sorted(folder.glob("*.onnx.json"))
    described = set()
    for path in sidecars:
        try:
            side = CanonicalModelSidecar.model_validate(json.loads(path.read_text()))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            problems.append(CanonicalModelProblem(file=path.name, message=f"the sidecar is not readable JSON ({exc})"))
            continue
        except ValidationError as exc:
            wrong = "; ".join(f"{'.'.join(str(p) for p in e['loc']) or 'sidecar'}: {e['msg']}" for e in exc.errors()[:3])
            problems.append(CanonicalModelProblem(file=path.name, message=f"the sidecar is invalid ({wrong})"))
            continue
        described.add(side.file)
        onnx = folder / side.file
        if side.file != f"{side.id}.onnx" or path.name != f"{side.id}.onnx.json":
            problems.append(CanonicalModelProblem(file=path.name, message=f"id {side.id!r} does not match the file names"))
        elif not onnx.is_file():
            problems.append(CanonicalModelProblem(file=path.name, message=f"{side.file} is missing"))
        elif _sha256(onnx) != side.sha256:
            problems.append(CanonicalModelProblem(file=side.file, message="its sha256 differs from the sidecar's: the file changed or is damaged"))
        else:
            models.append(side)
    for onnx in sorted(folder.glob("*.onnx")):
        if onnx.name not in described:
            problems.append(CanonicalModelProblem(file=onnx.name, message=f"no sidecar {onnx.name}.json next to it"))
    models.sort(key=lambda m: m.name.lower())
    return models, problems


def model_file(data_dir: Path, model_id: str) -> Path | None:
    """The network file of a usable model, or None."""
    if not _ID.match(model_id):
        return None
    models, _ = list_models(data_dir)
    for m in models:
        if m.id == model_id:
            return models_dir(data_dir) / m.file
    return None


def install_model(data_dir: Path, onnx_bytes: bytes, sidecar: dict) -> Path:
    """Write a network and its sidecar into the folder (each atomically, the network first)."""
    side = CanonicalModelSidecar.model_validate({**sidecar, "sha256": hashlib.sha256(onnx_bytes).hexdigest()})
    folder = models_dir(data_dir)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(folder / side.file, onnx_bytes)
    atomic_write(folder / f"{side.id}.onnx.json", dumps(side.model_dump(mode="json")))
    return folder / side.file
