"""Running a converted network both ways, for the converters' checks: the exported ONNX file in
onnxruntime (CPU) and the rebuilt PyTorch module."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def run_onnx(path: Path, x: np.ndarray, input_name: str = "input", output_name: str = "probabilities") -> np.ndarray:
    import onnxruntime as ort

    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    return sess.run([output_name], {input_name: x.astype(np.float32)})[0]


def run_torch(model, x: np.ndarray) -> np.ndarray:
    import torch

    with torch.no_grad():
        return model(torch.from_numpy(x.astype(np.float32))).numpy()
