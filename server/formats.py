"""The file formats' JSON Schemas, generated from their pydantic models (the one description of each).

    python -m server.formats    prints {"files": {name: JSON Schema}, "types": OpenAPI components}

``npm run gen:api`` writes the files to docs/formats/ (for anyone writing a tool that reads or
writes Mimic files) and the TypeScript types of the take to web/src/takes/schema.d.ts; ``npm test``
fails when either is stale. The files describe what a reader accepts (optional fields may be
left out); the types describe what a writer produces (every field present, null when empty).
"""

from __future__ import annotations

import json
import sys
from typing import Any

from pydantic import BaseModel

from recognition.classify.model_document import MODEL_VERSION, ExpressionModelDocument
from server.take_format.limits import TAKE_SCHEMA_VERSION
from server.take_format.schema import Take

FORMATS: dict[str, type[BaseModel]] = {
    f"take.v{TAKE_SCHEMA_VERSION}.schema.json": Take,
    f"expression-model.v{MODEL_VERSION}.schema.json": ExpressionModelDocument,
}
TYPES: tuple[type[BaseModel], ...] = (Take,)


def _untitled(schema: Any) -> Any:
    """Without pydantic's per-property titles ("Createdat"): the property name says it."""
    if isinstance(schema, dict):
        out = {k: _untitled(v) for k, v in schema.items()}
        for prop in (out.get("properties") or {}).values():
            if isinstance(prop, dict):
                prop.pop("title", None)
        return out
    return [_untitled(v) for v in schema] if isinstance(schema, list) else schema


def json_schema_file(name: str, model: type[BaseModel]) -> dict[str, Any]:
    """One format's JSON Schema, as a reader validates it.

    Draft 2020-12 (pydantic's dialect; the vitest reads it with Ajv's 2020 validator). No ``$schema``
    URL: the app names no outside address, and a validator is told the draft by how it is called.
    """
    return {"$id": name, **_untitled(model.model_json_schema(mode="validation"))}


def type_components() -> dict[str, Any]:
    """An OpenAPI document whose components are the written shapes (openapi-typescript makes the types)."""
    schemas: dict[str, Any] = {}
    for model in TYPES:
        schema = _untitled(model.model_json_schema(mode="serialization", ref_template="#/components/schemas/{model}"))
        schemas.update(schema.pop("$defs", {}))
        schemas[model.__name__] = schema
    return {"openapi": "3.1.0", "info": {"title": "Mimic file formats", "version": "1"}, "paths": {}, "components": {"schemas": schemas}}


def main() -> None:
    out = {"files": {name: json_schema_file(name, model) for name, model in FORMATS.items()}, "types": type_components()}
    json.dump(out, sys.stdout, indent=1, ensure_ascii=False)  # field order as in the models
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
