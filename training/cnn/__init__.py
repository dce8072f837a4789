"""Canonical expressions out of the box: the CNN (seed 000 Fig. 5) and the r-CNN (Fig. 6).

Modules: config (CNNConfig + presets seed000 / seed001 / seed002 / tiny), labels (canonical order,
synonyms, FER2013 / CK+ codes), datasets (FER2013 CSV, folder per class, CK+), augment (crop,
flip, aspect ratio), model (CanonicalCNN, RCNN), handcrafted (HoG + LBP -> PCA for the r-CNN),
checkpoint, train (CLI), export (ONNX + checks + test vectors), synthetic (generated smoke set),
smoke (the CI run). See docs/cnn.md.
"""

from .config import PRESETS, CNNConfig, ConvStage, preset
from .labels import CANONICAL_LABELS, canonical_label

__all__ = ["PRESETS", "CNNConfig", "ConvStage", "preset", "CANONICAL_LABELS", "canonical_label"]
