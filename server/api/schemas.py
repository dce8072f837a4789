"""Wire schemas of the expressions API: one class per role (Create / Update / Public / document).

Field names are camelCase on the wire (``server.api.common.Wire``). These classes are the contract
the TypeScript client types are generated from (``/api/openapi.json``), so every route names its
``response_model`` and input classes forbid unknown fields.
"""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, ConfigDict, Field, model_validator
from pydantic_core import PydanticCustomError

from recognition.classify.model_document import ExpressionModelDocument
from recognition.features.schema import BLOCK_NAMES
from server.api.common import Input, Name, Wire
from server.take_format.limits import MAX_CLOCK_MS

EXPORT_FORMAT = "mimic.expression-set"
EXPORT_VERSION = 1
METADATA_FORMAT = "mimic.expression-model-metadata"
METADATA_VERSION = 1
NEUTRAL = "neutral"

BlockName = Literal[BLOCK_NAMES]  # type: ignore[valid-type]  # the schema's block names, as an enum


# --- sets and expressions -------------------------------------------------------------------------


class ExpressionSetCreate(Input):
    """A new set; it starts with the neutral expression."""

    name: Name
    feature_blocks: list[BlockName] | None = Field(
        None,
        description="Feature blocks every recording of the set carries; stored in schema order. "
        "Default: every handcrafted block of the current feature schema (all but `cnn`, the canonical "
        "network's embedding, which a set must ask for).",
    )


class ExpressionSetUpdate(Input):
    """Rename a set."""

    name: Name


class ExpressionCreate(Input):
    """Add an expression to a set by name ('neutral' exists already)."""

    name: Name


class ExpressionUpdate(Input):
    """Rename an expression (the neutral one keeps its name)."""

    name: Name


class ExpressionPublic(Wire):
    """An expression of a set, with how much recorded material it has."""

    id: int
    set_id: int
    name: str
    is_neutral: bool
    recording_count: int
    frame_count: int
    created_at: str


class ExpressionSetSummary(Wire):
    """A set as listed."""

    id: int
    name: str
    feature_blocks: list[str]
    feature_schema_version: int
    current_model_id: int | None
    created_at: str
    updated_at: str


class ExpressionSetPublic(ExpressionSetSummary):
    """A set with its expressions and whether its current model matches its recordings."""

    feature_count: int
    expressions: list[ExpressionPublic]
    training_data_hash: str = Field(description="Hash of the recordings a model trained now would use.")
    model_up_to_date: bool | None = Field(description="Current model trained on exactly these recordings; null without one.")


# --- recordings -----------------------------------------------------------------------------------


def _capture_time(t: float) -> float:
    # NaN and infinities pass on to server.recordings, which names the frame; only a finite time
    # too far from any clock is refused here.
    if math.isfinite(t) and abs(t) > MAX_CLOCK_MS:
        raise PydanticCustomError(
            "capture_time", "is {t} ms; capture times are within ±{limit} ms (a year) of their clock: record it again", {"t": t, "limit": MAX_CLOCK_MS}
        )
    return t


CaptureTime = Annotated[float, AfterValidator(_capture_time), Field(json_schema_extra={"minimum": -MAX_CLOCK_MS, "maximum": MAX_CLOCK_MS})]


class Frame(Wire):
    """One captured frame."""

    timestamp_ms: CaptureTime = Field(description="Capture time in milliseconds; non-decreasing within a recording.")
    features: dict[str, list[float]] = Field(
        description="Feature blocks by name (recognition.features.schema), exactly the set's blocks, each of its schema size."
    )
    landmarks: list[list[float]] | None = Field(None, description="478 [x, y, z] mesh points; on every frame or none.")
    crop: str | None = Field(
        None,
        description="The 100x100 grey face crop: base64 of 10000 raw uint8 bytes, row-major; on every frame or none.",
    )


class RecordingData(Wire):
    """A recording's frames: the upload body, the download, and the form used inside export files."""

    model_config = ConfigDict(extra="forbid")

    feature_schema_version: int = Field(description="recognition.features.schema.FEATURE_SCHEMA_VERSION the features follow.")
    frames: list[Frame]


class RecordingPublic(Wire):
    """A stored recording's metadata."""

    id: int
    expression_id: int
    set_id: int
    frame_count: int
    duration_ms: float
    has_landmarks: bool
    has_crops: bool
    sha256: str = Field(description="Hash of the canonical content (same after export and import).")
    size_bytes: int
    created_at: str
    updated_at: str


# --- models ---------------------------------------------------------------------------------------


class ModelMetadata(Wire):
    """The sidecar written next to every model file."""

    format: Literal[METADATA_FORMAT] = METADATA_FORMAT  # type: ignore[valid-type]
    version: Literal[METADATA_VERSION] = METADATA_VERSION  # type: ignore[valid-type]
    labels: list[str]
    feature_schema: str | int | float
    feature_schema_version: int
    feature_blocks: list[str]
    training_data_hash: str
    code_version: str
    model_sha256: str = Field(description="sha256 of the model file's bytes.")
    created_at: str
    trained_with: dict[str, Any] = Field(default_factory=dict)


class ModelPublic(Wire):
    """A trained model of a set (its JSON is at /api/models/{modelId}/document)."""

    id: int
    set_id: int
    version: int = Field(description="1, 2, ... per set, in training order.")
    is_current: bool
    job_id: int | None
    size_bytes: int
    metadata: ModelMetadata


# --- training jobs --------------------------------------------------------------------------------

JobStatus = Literal["queued", "running", "succeeded", "failed"]


class TrainingJobCreate(Input):
    """Options of a training run."""

    seed: int = Field(0, ge=0, le=2**31 - 1, description="The only source of randomness; same seed, same model.")


class TrainingJobPublic(Wire):
    """A training job: where it is, and the model it made."""

    id: int
    set_id: int
    status: JobStatus
    progress: float = Field(ge=0, le=1)
    stage: str
    error: str | None
    model_id: int | None
    worker_pid: int | None = Field(description="The worker process while it runs.")
    training_data_hash: str
    created_at: str
    started_at: str | None
    finished_at: str | None


# --- export / import ------------------------------------------------------------------------------


class ExportedSet(Wire):
    """A set's own fields in an export file."""

    model_config = ConfigDict(extra="forbid")

    name: Name
    feature_blocks: list[BlockName]
    feature_schema_version: int


class ExportedExpression(Wire):
    """An expression and its recordings in an export file."""

    model_config = ConfigDict(extra="forbid")

    name: Name
    is_neutral: bool = False
    recordings: list[RecordingData] = Field(default_factory=list)


def _first_non_finite(value: Any) -> tuple[str, float] | None:
    """Where the first NaN / Infinity in a parsed JSON value is (``document.trainedWith.c``), in document order."""
    stack: list[tuple[str, Any]] = [("", value)]
    while stack:
        where, v = stack.pop()
        if type(v) is float:
            if not math.isfinite(v):
                return where, v
        elif isinstance(v, dict):
            stack.extend((f"{where}.{k}" if where else str(k), x) for k, x in reversed(v.items()))
        elif isinstance(v, list):
            stack.extend((f"{where}[{i}]", x) for i, x in reversed(list(enumerate(v))))
    return None


class ExportedModel(Wire):
    """The set's current model in an export file."""

    model_config = ConfigDict(extra="forbid")

    document: ExpressionModelDocument
    metadata: ModelMetadata

    @model_validator(mode="before")
    @classmethod
    def _finite(cls, data: Any) -> Any:
        # JSON has no NaN or Infinity, but Python's parser reads them; free-form parts (trainedWith,
        # featureSchema, later additions) would store one as null. Refused, wherever it is.
        bad = _first_non_finite(data)
        if bad is not None:
            where, v = bad
            what = "NaN" if v != v else ("-" if v < 0 else "") + "Infinity"
            raise PydanticCustomError(
                "finite_number", "{where} is {what}, which is not a JSON number; export the set again", {"where": where, "what": what}
            )
        return data


class ExpressionSetExport(Wire):
    """One file holding a whole set: written by export, read back by import (which assigns new ids)."""

    model_config = ConfigDict(extra="forbid")

    format: Literal[EXPORT_FORMAT] = EXPORT_FORMAT  # type: ignore[valid-type]
    version: Literal[EXPORT_VERSION] = EXPORT_VERSION  # type: ignore[valid-type]
    exported_at: str | None = None
    code_version: str | None = None
    set: ExportedSet
    expressions: list[ExportedExpression]
    model: ExportedModel | None = None
