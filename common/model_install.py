"""User-trained canonical-expression networks in the data folder: their sidecar, and installing one.

Layout under ``data_dir``::

    canonical-models/<id>.onnx        the network (python -m training.cnn.export --install)
    canonical-models/<id>.onnx.json   its sidecar (CanonicalModelSidecar)

The sidecar says how the app feeds the network (input tensor, crop, label order). Training installs
a network here; the server lists what is installed (``server/canonical_models.py``) and the
evaluation accepts a user network by the same sidecar (``recognition/evaluation/networks.py``).
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from common.data_folder import atomic_write, dumps

CANONICAL_MODELS_DIR = "canonical-models"
SIDECAR_FORMAT = "mimic.canonical-model"
ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"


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


def models_dir(data_dir: Path) -> Path:
    """The folder installed networks live in."""
    return data_dir / CANONICAL_MODELS_DIR


def install_model(data_dir: Path, onnx_bytes: bytes, sidecar: dict) -> Path:
    """Write a network and its sidecar into the folder (each atomically, the network first)."""
    side = CanonicalModelSidecar.model_validate({**sidecar, "sha256": hashlib.sha256(onnx_bytes).hexdigest()})
    folder = models_dir(data_dir)
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write(folder / side.file, onnx_bytes)
    atomic_write(folder / f"{side.id}.onnx.json", dumps(side.model_dump(mode="json")))
    return folder / side.file
