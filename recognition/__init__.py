"""Mimic's expression-recognition package, shared by `server/` and `training/` (never copied).

`recognition.features` turns MediaPipe landmarks, blendshapes and a normalised grey face crop into
the feature blocks the recogniser is trained on; the TypeScript port in `web/src/features/` is
checked against the vectors this package writes (`python -m recognition.vectors_features`).
"""
