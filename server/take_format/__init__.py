"""The take format (schema version 1): validation, canonical serialisation and the shared test vectors.

This is the reference of web/src/takes/validate.ts: the same rules, the same limits and the same
messages (tests/vectors/take_v1.json, written by ``python -m server.take_format vectors``, is
checked by both test suites). web/src/takes/format.ts documents every field.

``serialize_take`` writes exactly what ``serializeTake`` writes in the browser (same key order,
JavaScript's number formatting), so a take exported by either side and imported by the other
exports back byte for byte.

Modules: ``schema`` (the pydantic models: the format's one description), ``limits`` (constants, the
error), ``problems`` (a schema violation worded for the user), ``scanner`` (strict JSON and where it breaks), ``validate``
(the rules), ``writer`` (the canonical text), ``vectors`` (the shared test vectors and the command line).
"""

from .limits import (  # noqa: F401
    BLENDSHAPE_COUNT,
    CANONICAL_LABELS,
    LANDMARK_VALUES,
    MATRIX_VALUES,
    MAX_FRAMES,
    MAX_LABELS,
    MAX_NAME_CHARS,
    MAX_SEGMENTS,
    TAKE_FEATURE_BLOCKS,
    TAKE_FORMAT,
    TAKE_SCHEMA_VERSION,
    TakeFormatError,
)
from .schema import (  # noqa: F401
    FRAME_KEYS,
    RIG_BOOLEANS,
    RIG_KEYS,
    TAKE_KEYS,
    Take,
)
from .scanner import (  # noqa: F401
    json_problem,
    parse_json_text,
)
from .validate import (  # noqa: F401
    parse_take,
    validate_character,
    validate_duration,
    validate_fps,
    validate_frame,
    validate_frames,
    validate_header,
    validate_name,
    validate_recognizer,
    validate_source,
    validate_take,
    validate_track,
)
from .writer import (  # noqa: F401
    js_number,
    serialize_frames,
    serialize_take,
    to_json,
)
from .vectors import (  # noqa: F401
    INVALID_VARIANTS,
    VECTORS_FORMAT,
    VECTORS_GENERATOR,
    VECTORS_PATH,
    VECTORS_VERSION,
    apply_variant,
    build_vectors,
    main,
    render_vectors,
    vector_take,
)
