"""Convert face-api's FaceExpressionNet (npm @vladmandic/face-api) into ONNX.

    python -m training.convert.faceapi [--out models/canonical/face_expression.onnx] [--no-card]

Reads the weights manifest and .bin from node_modules/@vladmandic/face-api/model (nothing is
downloaded), dequantises them (uint8 per tensor: value = q * scale + min; biases float32),
rebuilds the graph in PyTorch from face-api's source (src/faceFeatureExtractor/denseBlock.ts,
FaceFeatureExtractor.ts, src/faceProcessor/FaceProcessor.ts, FaceExpressionNet.ts), exports
ONNX (opset 17, float32), runs the ONNX checker, compares onnxruntime with PyTorch and with the
tfjs reference vectors (tests/vectors/canonical_faceapi.v1.json), and writes the sidecar
<out>.json and the model card MODEL_CARD_face_expression.md next to the model.

The ONNX model takes 'input' [N, 112, 112, 3] float32, RGB 0..255 (NHWC, the layout of
ImageData), and returns 'probabilities' [N, 7] (softmax) and 'features' [N, 256], the pooled
last-conv activations the FC layer reads (the `cnn` feature block of custom expressions; one
graph, so the embedding costs nothing beyond the probabilities). The mean subtraction and the
division by 255 are inside the graph.

Graph (face-api): x = (rgb - [122.782, 117.001, 104.298]) / 255, then four dense blocks
(32, 64, 128, 256 channels), each
    out1 = relu(conv0(x))            conv0: stride 2; a plain 3x3 conv in dense0, else separable
    out2 = conv1(out1)               conv1..3: depthwise-separable 3x3, stride 1, with bias
    out3 = conv2(relu(out1 + out2))
    out4 = conv3(relu(out1 + out2 + out3))
    y    = relu(out1 + out2 + out3 + out4)
then a 7x7 average pool (7 -> 1), FC 256 -> 7, softmax. Every conv pads 'same' as TensorFlow
does: stride 1 pads 1 on every side, stride 2 on an even input pads 0 top/left and 1
bottom/right (symmetric padding shifts the sampling grid by one pixel and flips predictions).
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import json
import sys
import warnings
from pathlib import Path

import numpy as np

from . import runtime
from .runtime import run_torch
from .onnx_passes import fold_constants, fold_pads

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = "@vladmandic/face-api"
PACKAGE_DIR = ROOT / "node_modules" / "@vladmandic" / "face-api"
MANIFEST = "model/face_expression_model-weights_manifest.json"
DEFAULT_OUT = ROOT / "models" / "canonical" / "face_expression.onnx"
VECTORS_PATH = ROOT / "tests" / "vectors" / "canonical_faceapi.v1.json"
CARD_NAME = "MODEL_CARD_face_expression.md"

LABELS = ("neutral", "happy", "sad", "angry", "fearful", "disgusted", "surprised")
MEAN_RGB = (122.782, 117.001, 104.298)
SIZE = 112
CHANNELS = (32, 64, 128, 256)
OPSET = 17
INPUT_NAME, OUTPUT_NAME, FEATURES_NAME = "input", "probabilities", "features"
FEATURES_SIZE = CHANNELS[-1]


def sha256_file(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def package_info(pkg_dir: Path = PACKAGE_DIR) -> dict:
    """Version, licence and sha256 of the weight files of the installed face-api package."""
    pkg_json = pkg_dir / "package.json"
    if not pkg_json.exists():
        raise FileNotFoundError(f"{pkg_dir} is missing: run `npm install` (face-api is a devDependency)")
    meta = json.loads(pkg_json.read_text())
    manifest = json.loads((pkg_dir / MANIFEST).read_text())
    members = [MANIFEST] + [f"model/{p}" for group in manifest for p in group["paths"]]
    return {
        "package": meta["name"], "version": meta["version"], "licence": meta.get("license", "?"),
        "files": {m: sha256_file(pkg_dir / m) for m in members},
    }


def load_weights(pkg_dir: Path = PACKAGE_DIR) -> dict[str, np.ndarray]:
    """Name -> float32 array (TensorFlow layout) from the tfjs weights manifest and its shards."""
    manifest = json.loads((pkg_dir / MANIFEST).read_text())
    out: dict[str, np.ndarray] = {}
    for group in manifest:
        data = b"".join((pkg_dir / "model" / p).read_bytes() for p in group["paths"])
        pos = 0
        for spec in group["weights"]:
            count = int(np.prod(spec["shape"], dtype=np.int64))
            q = spec.get("quantization")
            if q is None:
                if spec["dtype"] != "float32":
                    raise ValueError(f"{spec['name']}: unsupported dtype {spec['dtype']}")
                arr = np.frombuffer(data, np.float32, count, pos).copy()
                pos += 4 * count
            elif q["dtype"] == "uint8":
                raw = np.frombuffer(data, np.uint8, count, pos)
                # tfjs io.decodeWeights: v * scale + min, computed in float32 into a Float32Array
                arr = (raw.astype(np.float64) * q["scale"] + q["min"]).astype(np.float32)
                pos += count
            else:
                raise ValueError(f"{spec['name']}: unsupported quantization {q['dtype']}")
            out[spec["name"]] = arr.reshape(spec["shape"])
        if pos != len(data):
            raise ValueError(f"weights manifest uses {pos} bytes of {len(data)}")
    return out


def build_torch_model(weights: dict[str, np.ndarray]):
    """The PyTorch module with face-api's weights (NHWC 0..255 RGB in, softmax probabilities out)."""
    import torch
    from torch import nn
    from torch.nn import functional as F

    def t(a: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))

    def same_pad(size: int, k: int, s: int) -> tuple[int, int]:
        """TensorFlow 'SAME': total padding, the smaller half before (top/left)."""
        out = -(-size // s)
        total = max((out - 1) * s + k - size, 0)
        return total // 2, total - total // 2

    class Conv(nn.Module):
        """3x3 conv (plain, or depthwise then 1x1 pointwise) + bias with TensorFlow SAME padding."""

        def __init__(self, prefix: str, stride: int, separable: bool, size_in: int):
            super().__init__()
            self.stride = stride
            before, after = same_pad(size_in, 3, stride)
            self.pad = (before, after, before, after)  # F.pad order: left, right, top, bottom
            if separable:
                dw = weights[f"{prefix}/depthwise_filter"]  # [3, 3, C, 1]
                pw = weights[f"{prefix}/pointwise_filter"]  # [1, 1, C, Cout]
                c, cout = dw.shape[2], pw.shape[3]
                self.depthwise = nn.Conv2d(c, c, 3, stride, 0, groups=c, bias=False)
                self.depthwise.weight.data = t(dw.transpose(2, 3, 0, 1))
                self.conv = nn.Conv2d(c, cout, 1, 1, 0, bias=True)
                self.conv.weight.data = t(pw.transpose(3, 2, 0, 1))
            else:
                f = weights[f"{prefix}/filters"]  # [3, 3, Cin, Cout]
                self.depthwise = None
                self.conv = nn.Conv2d(f.shape[2], f.shape[3], 3, stride, 0, bias=True)
                self.conv.weight.data = t(f.transpose(3, 2, 0, 1))
            self.conv.bias.data = t(weights[f"{prefix}/bias"])

        def forward(self, x):
            x = F.pad(x, self.pad)
            if self.depthwise is not None:
                x = self.depthwise(x)
            return self.conv(x)

    class DenseBlock4(nn.Module):
        def __init__(self, prefix: str, first: bool, size_in: int):
            super().__init__()
            size = -(-size_in // 2)
            self.conv0 = Conv(f"{prefix}/conv0", 2, not first, size_in)
            self.conv1 = Conv(f"{prefix}/conv1", 1, True, size)
            self.conv2 = Conv(f"{prefix}/conv2", 1, True, size)
            self.conv3 = Conv(f"{prefix}/conv3", 1, True, size)

        def forward(self, x):
            out1 = torch.relu(self.conv0(x))
            out2 = self.conv1(out1)
            out3 = self.conv2(torch.relu(out1 + out2))
            out4 = self.conv3(torch.relu(out1 + (out2 + out3)))
            return torch.relu(out1 + (out2 + (out3 + out4)))

    class FaceExpressionNet(nn.Module):
        def __init__(self):
            super().__init__()
            self.register_buffer("mean", torch.tensor(MEAN_RGB, dtype=torch.float32).reshape(1, 1, 1, 3))
            blocks, size = [], SIZE
            for i, _ in enumerate(CHANNELS):
                blocks.append(DenseBlock4(f"dense{i}", i == 0, size))
                size = -(-size // 2)
            self.blocks = nn.Sequential(*blocks)
            fc_w = weights["fc/weights"]  # [256, 7]
            self.fc = nn.Linear(fc_w.shape[0], fc_w.shape[1])
            self.fc.weight.data = t(fc_w.T)
            self.fc.bias.data = t(weights["fc/bias"])

        def forward(self, x):  # x: [N, 112, 112, 3] RGB 0..255
            x = (x - self.mean) / 255.0
            x = self.blocks(x.permute(0, 3, 1, 2))
            x = x.mean(dim=(2, 3))  # tf.avgPool 7x7, stride 2, 'valid' on the 7x7 map
            return torch.softmax(self.fc(x), dim=1), x

    used = set(weights)
    names_in_model = {"fc/weights", "fc/bias"}
    for i in range(len(CHANNELS)):
        for j in range(4):
            p = f"dense{i}/conv{j}"
            names_in_model |= ({f"{p}/filters", f"{p}/bias"} if i == 0 and j == 0 else
                               {f"{p}/depthwise_filter", f"{p}/pointwise_filter", f"{p}/bias"})
    if used != names_in_model:
        raise ValueError(f"weights not matching the graph: unused {sorted(used - names_in_model)}, "
                         f"missing {sorted(names_in_model - used)}")
    return FaceExpressionNet().eval()


def export_onnx(model, out: Path) -> None:
    import onnx
    import torch

    dummy = torch.full((1, SIZE, SIZE, 3), 128.0)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".part.onnx")
    with warnings.catch_warnings():
        # The TorchScript exporter is deprecated in favour of dynamo (which needs onnxscript) and
        # warns that it cannot fold the pads subgraph; fold_constants does that below.
        warnings.simplefilter("ignore")
        torch.onnx.export(model, (dummy,), str(tmp), dynamo=False, opset_version=OPSET,
                          input_names=[INPUT_NAME], output_names=[OUTPUT_NAME, FEATURES_NAME],
                          dynamic_axes={INPUT_NAME: {0: "batch"}, OUTPUT_NAME: {0: "batch"}, FEATURES_NAME: {0: "batch"}},
                          do_constant_folding=True)
    m = fold_pads(fold_constants(onnx.load(str(tmp))))
    m.doc_string = ("face-api FaceExpressionNet (npm @vladmandic/face-api, MIT), converted by "
                    "python -m training.convert.faceapi. Input NHWC RGB 0..255 112x112 face crop.")
    meta = {"labels": json.dumps(list(LABELS)), "input_layout": "NHWC RGB float32 0..255",
            "preprocessing": "inside the graph: (x - [122.782, 117.001, 104.298]) / 255",
            "source": PACKAGE, "licence": "MIT"}
    del m.metadata_props[:]
    for k, v in meta.items():
        m.metadata_props.add(key=k, value=v)
    onnx.checker.check_model(m, full_check=True)
    onnx.save(m, str(tmp))
    tmp.replace(out)


def decode_input(b64: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), np.uint8).reshape(SIZE, SIZE, 3)


def load_vectors(path: Path = VECTORS_PATH) -> dict:
    return json.loads(Path(path).read_text())


def run_onnx(path: Path, x: np.ndarray, output: str = OUTPUT_NAME) -> np.ndarray:
    return runtime.run_onnx(path, x, INPUT_NAME, output)


def verify(model, onnx_path: Path, vectors: dict | None) -> dict:
    """Max abs differences: onnxruntime vs PyTorch (vector inputs + seeded noise), and vs tfjs."""
    rng = np.random.default_rng(0)
    extra = rng.integers(0, 256, (4, SIZE, SIZE, 3)).astype(np.float32)
    inputs = [extra]
    if vectors:
        inputs.insert(0, np.stack([decode_input(c["rgb_b64"]) for c in vectors["cases"]]).astype(np.float32))
    x = np.concatenate(inputs)
    p_torch, f_torch = run_torch(model, x)
    res = runtime.compare(run_onnx(onnx_path, x), p_torch, vectors, LABELS, "tfjs")
    res["features_onnxruntime_vs_torch_max_abs"] = float(np.abs(run_onnx(onnx_path, x, FEATURES_NAME) - f_torch).max())
    return res


def write_sidecar(onnx_path: Path, info: dict, check: dict, vectors_path: Path) -> dict:
    import onnx
    import onnxruntime
    import torch

    side = {
        "file": onnx_path.name,
        "sha256": sha256_file(onnx_path),
        "bytes": onnx_path.stat().st_size,
        "format": f"ONNX, opset {OPSET}, float32",
        "task": "canonical facial expression, 7 classes",
        "labels": list(LABELS),
        "input": {"name": INPUT_NAME, "shape": ["batch", SIZE, SIZE, 3], "dtype": "float32",
                  "layout": "NHWC", "range": "RGB 0..255 (not normalised)",
                  "crop": "tight bounding box of the MediaPipe face landmarks (optionally scaled 1.07x), "
                          "zero-padded to a centred square, resized to 112x112"},
        "output": {"name": OUTPUT_NAME, "shape": ["batch", len(LABELS)], "dtype": "float32",
                   "meaning": "softmax probabilities in label order"},
        "outputs": [
            {"name": OUTPUT_NAME, "shape": ["batch", len(LABELS)], "meaning": "softmax probabilities in label order"},
            {"name": FEATURES_NAME, "shape": ["batch", FEATURES_SIZE],
             "meaning": "the pooled last-conv activations (7x7 average of dense3's 256 channels) the FC layer reads: "
                        "the `cnn` feature block of custom expressions"},
        ],
        "preprocessing": {"in_graph": True, "mean_rgb": list(MEAN_RGB), "divisor": 255.0, "std": None},
        "provenance": {
            "registry": "npm", "package": info["package"], "version": info["version"],
            "members": info["files"],
            "converter": "python -m training.convert.faceapi",
            "tools": {"torch": torch.__version__, "onnx": onnx.__version__, "onnxruntime": onnxruntime.__version__},
            "reference_vectors": str(vectors_path.relative_to(ROOT)) if vectors_path.is_relative_to(ROOT) else str(vectors_path),
        },
        "licence": f"{info['licence']} (face-api, Copyright (c) Vladimir Mandic; original face-api.js, Copyright (c) Vincent Mühler)",
        "verification": check,
        "model_card": CARD_NAME,
    }
    path = onnx_path.with_name(onnx_path.name + ".json")
    tmp = path.with_suffix(".part")
    tmp.write_text(json.dumps(side, indent=2, ensure_ascii=False) + "\n")
    tmp.replace(path)
    return side


def write_card(out_dir: Path, side: dict) -> Path:
    from .faceapi_card import render

    path = out_dir / CARD_NAME
    path.write_text(render(side))
    return path


def convert(out: Path = DEFAULT_OUT, vectors_path: Path = VECTORS_PATH, card: bool = True, log=print) -> dict:
    info = package_info()
    log(f"{info['package']}@{info['version']}: {', '.join(info['files'])}")
    weights = load_weights()
    model = build_torch_model(weights)
    export_onnx(model, out)
    vectors = load_vectors(vectors_path) if vectors_path.exists() else None
    if vectors is None:
        log(f"warning: {vectors_path} missing; run python -m training.convert.faceapi_vectors")
    check = verify(model, out, vectors)
    side = write_sidecar(out, info, check, vectors_path)
    log(json.dumps(check, indent=2))
    if vectors and check["onnxruntime_vs_tfjs_max_abs"] > check["tolerance_abs"]:
        raise RuntimeError(f"ONNX differs from the tfjs reference by {check['onnxruntime_vs_tfjs_max_abs']:.3g}")
    if card:
        log(f"wrote {write_card(out.parent, side)}")
    log(f"wrote {out} ({side['bytes']} bytes, sha256 {side['sha256'][:12]}...) and {out.name}.json")
    return side


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Convert face-api's FaceExpressionNet into ONNX.")
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--vectors", type=Path, default=VECTORS_PATH)
    ap.add_argument("--no-card", action="store_true", help="do not (re)write the model card")
    args = ap.parse_args(argv)
    convert(args.out.resolve(), args.vectors.resolve(), card=not args.no_card)
    return 0


if __name__ == "__main__":
    sys.exit(main())
