"""Print the API's OpenAPI schema: the contract the TypeScript client types are generated from.

    python -m server.openapi > schema.json    (npm run gen:api does this and writes web/src/api/schema.d.ts)
"""

from __future__ import annotations

import json
import sys

from server.api import create_api


def openapi_schema() -> dict:
    """The /api sub-application's schema, with its mount prefix as the server URL."""
    schema = create_api().openapi()
    schema["servers"] = [{"url": "/api"}]
    return schema


if __name__ == "__main__":
    json.dump(openapi_schema(), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
