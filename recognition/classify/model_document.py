"""The expression model file (format "mimic.expression-model", version 1) as pydantic models: its one description.

``model.py`` writes it (``model_to_json``) and loads it into arrays (``model_from_json``, which also
checks what a schema cannot say: every vector as long as featureCount or the selection, one
ensemble and one threshold per label, a transition matrix that exists). The server's API returns
and imports documents of this class, its JSON Schema is docs/formats/expression-model.v1.schema.json
and the TypeScript type (web/src/api/schema.d.ts ``ExpressionModelDocument``) is generated from it.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

MODEL_FORMAT = "mimic.expression-model"
MODEL_VERSION = 1

Finite = Annotated[float, Field(allow_inf_nan=False)]


class _Doc(BaseModel):
    # The model JSON is recognition's format, already camelCase; keep its names verbatim.
    model_config = ConfigDict(extra="forbid")


class SvmDocument(_Doc):
    """One linear SVM acting on standardised features."""

    w: list[Finite] = Field(description="One weight per SVM input (featureCount, or the transform's outputs).")
    b: Finite


class EnsembleDocument(_Doc):
    """One expression's ensemble: its SVMs and their initial weights."""

    svms: list[SvmDocument]
    weights: list[Finite]


class StandardisationDocument(_Doc):
    """z = (x - mean) / std."""

    mean: list[Finite]
    std: list[Finite]


class HmmParamsDocument(_Doc):
    """The four free transition weights."""

    neutralStay: Finite
    neutralLeave: Finite
    expressionStay: Finite
    expressionSwitch: Finite


class HmmDocument(_Doc):
    """Smoothing settings."""

    params: HmmParamsDocument
    thresholds: dict[str, Finite] = Field(description="One per non-neutral label.")
    temperature: Finite = Field(gt=0)


class ProjectionDocument(_Doc):
    """PCA fitted at training time: p = components · (z − mean), k rows of d_sel values."""

    mean: list[Finite]
    components: list[list[Finite]]


class InputTransformDocument(_Doc):
    """Region selection and PCA in front of the SVMs (recognition.classify.model)."""

    # exclude_if: an absent field stays absent when a document is dumped (export/import round trips).
    selectedIndices: list[Annotated[int, Field(ge=0)]] | None = Field(
        default=None,
        exclude_if=lambda v: v is None,
        description="Ascending indices into the raw feature vector that are kept (the selected hog/lbp "
        "regions plus every geometric value); absent means all featureCount values.",
    )
    projection: ProjectionDocument | None = Field(
        default=None,
        exclude_if=lambda v: v is None,
        description="Applied to the standardised selected values; the SVMs act on its k outputs.",
    )


class ExpressionModelDocument(_Doc):
    """A trained model exactly as recognition.classify.model.model_to_json writes it (version 1)."""

    model_config = ConfigDict(extra="allow")  # later minor additions must survive a round trip

    format: Literal[MODEL_FORMAT]  # type: ignore[valid-type]
    version: Literal[MODEL_VERSION]  # type: ignore[valid-type]
    labels: list[Annotated[str, Field(min_length=1)]] = Field(min_length=2, description="Distinct; labels[0] is the neutral state.")
    featureSchema: str | int | float = Field(description="The feature extractor the model was trained on, e.g. \"v1:eq5+mesh+blendshapes\".")
    featureCount: int = Field(ge=1, description="d: the raw feature vector's length.")
    standardisation: StandardisationDocument
    ensembles: dict[str, EnsembleDocument]
    hmm: HmmDocument
    beta: Finite = Field(ge=0, lt=1, description="Eq. 12 decay per conflicting frame.")
    trainedWith: dict[str, Any] = Field(default_factory=dict)
    inputTransform: InputTransformDocument | None = Field(
        default=None,
        exclude_if=lambda v: v is None,
        description="Optional. When present, a frame's featureCount values are cut to selectedIndices, "
        "standardised (standardisation then has that many entries) and projected; the SVM weights have one "
        "entry per projected value. Absent: the SVMs act on the standardised features (original version 1).",
    )
