"""The canonical networks installed in the data folder, as the settings list offers them.

The layout, the sidecar and installing are in :mod:`common.model_install`. The listing checks each
sidecar and its network's sha256, and reports every file it cannot offer with the reason, so a bad
file never hides the good ones or stops the server.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

from pydantic import BaseModel, ValidationError

from common.model_install import ID_PATTERN, CanonicalModelSidecar, models_dir

_ID = re.compile(ID_PATTERN)


class CanonicalModelProblem(BaseModel):
    """A file in the folder that cannot be offered, and why."""

    file: str
    message: str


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
