"""Converters of pretrained canonical-expression networks from registry packages into ONNX.

    python -m training.convert.faceapi --out models/canonical/face_expression.onnx   # the default
    python -m training.convert.faceapi_vectors   # one-off: tfjs reference outputs (tests/vectors)

See models/canonical/MODEL_CARD_*.md for provenance, preprocessing and limits.
"""
