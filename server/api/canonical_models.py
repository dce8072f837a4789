"""GET /api/canonical-models: the user-trained canonical networks the settings can choose, and their files.

A network is installed into the data folder by ``python -m training.cnn.export CKPT --out m.onnx
--install`` (see :mod:`common.model_install`); the listing names every file it cannot offer and
why, so the page can say so while the built-in networks keep working.
"""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, HTTPException, Path
from fastapi.responses import FileResponse
from common.model_install import ID_PATTERN
from server.api.common import ErrorResponse, Wire
from server.api.deps import AppSettings
from server.canonical_models import list_models, model_file

_ERRORS = {
    404: {"model": ErrorResponse, "description": "No usable model with that id."},
    422: {"model": ErrorResponse, "description": "The request is invalid; detail names the problem."},
}
router = APIRouter(prefix="/canonical-models", tags=["canonical models"], responses=_ERRORS)

ModelId = Annotated[str, Path(alias="modelId", pattern=ID_PATTERN, description="The model's id (its file name without .onnx).")]


class CanonicalModelInputPublic(Wire):
    name: str
    shape: list[int | str]
    layout: str
    range: str
    crop: str


class CanonicalModelPublic(Wire):
    """One usable network: how to feed it, and where its file is."""

    id: str
    name: str
    labels: list[str]
    input: CanonicalModelInputPublic
    output_name: str
    url: str
    sha256: str


class CanonicalModelProblemPublic(Wire):
    file: str
    message: str


class CanonicalModelList(Wire):
    models: list[CanonicalModelPublic]
    problems: list[CanonicalModelProblemPublic]


@router.get("", response_model=CanonicalModelList, operation_id="listCanonicalModels")
def list_canonical_models(settings: AppSettings) -> CanonicalModelList:
    """The installed networks (from their sidecars), and every file that cannot be used, with the reason."""
    models, problems = list_models(settings.data_dir)
    return CanonicalModelList(
        models=[
            CanonicalModelPublic(
                id=m.id, name=m.name, labels=m.labels, input=CanonicalModelInputPublic(**m.input.model_dump()),
                output_name=m.output, url=f"/api/canonical-models/{m.id}/model", sha256=m.sha256,
            )
            for m in models
        ],
        problems=[CanonicalModelProblemPublic(file=p.file, message=p.message) for p in problems],
    )


@router.get(
    "/{modelId}/model",
    operation_id="getCanonicalModelFile",
    response_class=FileResponse,
    responses={200: {"content": {"application/octet-stream": {}}, "description": "The ONNX file."}},
)
def get_canonical_model_file(model_id: ModelId, settings: AppSettings) -> FileResponse:
    """The network's ONNX file (only for a model the listing offers: sidecar valid, sha256 matching)."""
    path = model_file(settings.data_dir, model_id)
    if path is None:
        raise HTTPException(404, f"No usable canonical model {model_id!r}: GET /api/canonical-models lists them and their problems")
    return FileResponse(path, media_type="application/octet-stream", headers={"Cache-Control": "no-store"})
