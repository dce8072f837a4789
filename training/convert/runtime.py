"""Running a converted network both ways, for the converters' checks: the exported ONNX file in
onnxruntime (CPU) and the rebuilt PyTorch module."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def run_onnx(path: Path, x: np.ndarray, input_name: str = "input", output_name: str = "probabilities") -> np.ndarray:
    import onnxruntime as ort

    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    return sess.run([output_name], {input_name: x.astype(np.float32)})[0]


def run_torch(model, x: np.ndarray):
    """The module's output as numpy; a tuple of arrays for a module with several outputs."""
    import torch

    with torch.no_grad():
        out = model(torch.from_numpy(x.astype(np.float32)))
    return tuple(o.numpy() for o in out) if isinstance(out, tuple) else out.numpy()


def compare(p_ort: np.ndarray, p_torch: np.ndarray, vectors: dict | None, labels, reference: str) -> dict:
    """The converters' check numbers: onnxruntime vs PyTorch on every input, and both vs the
    original framework's outputs (`reference`, e.g. "tfjs") on the vector cases, which come first."""
    res = {"onnxruntime_vs_torch_max_abs": float(np.abs(p_ort - p_torch).max()), "inputs_checked": int(len(p_ort))}
    if vectors:
        n = len(vectors["cases"])
        expected = np.array([c["expected"] for c in vectors["cases"]])
        res[f"onnxruntime_vs_{reference}_max_abs"] = float(np.abs(p_ort[:n] - expected).max())
        res[f"torch_vs_{reference}_max_abs"] = float(np.abs(p_torch[:n] - expected).max())
        res["tolerance_abs"] = vectors["tolerance"]["abs"]
        res["labels_agree"] = bool((p_ort[:n].argmax(1) == expected.argmax(1)).all())
        res["cases"] = {c["name"]: {"label": labels[int(p_ort[i].argmax())], "p": round(float(p_ort[i].max()), 4)}
                        for i, c in enumerate(vectors["cases"])}
    return res
