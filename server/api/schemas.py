"""Wire schemas of the expressions API: one class per role (Create / Update / Public / document).

Field names are camelCase on the wire (``server.api.common.Wire``). These classes are the contract
the TypeScript client types are generated from (``/api/openapi.json``), so every route names its
``response_model`` and input classes forbid unknown fields.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import ConfigDict, Field

from recognition.classify.model_document import ExpressionModelDocument
from recognition.features.schema import BLOCK_NAMES
from server.api.common import Input, Name, Wire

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


class Frame(Wire):
    """One captured frame."""

    timestamp_ms: float = Field(description="Capture time in milliseconds; non-decreasing within a recording.")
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


class ExportedModel(Wire):
    """The set's current model in an export file."""

    model_config = ConfigDict(extra="forbid")

    document: ExpressionModelDocument
    metadata: ModelMetadata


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
