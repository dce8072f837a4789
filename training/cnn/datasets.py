"""Dataset loaders for the formats users have: FER2013 CSV, a folder per class, the CK+ layout.

Every loader returns a ``FaceDataset``: square uint8 grey images resized to the config's
input_size, canonical label indices (labels.CANONICAL_LABELS), and where the data says so a
predefined split (``usage``) or subject ids (``groups``) for a subject-disjoint split. Anything
malformed raises ``DatasetError`` naming the file (and line) and what was expected.

Formats:
  FER2013 CSV   columns emotion,pixels[,Usage] (Kaggle's fer2013.csv; train.csv without Usage also
                works). pixels = 48 * 48 space-separated grey values 0-255, row-major. emotion uses
                FER's order 0=Angry 1=Disgust 2=Fear 3=Happy 4=Sad 5=Surprise 6=Neutral. Usage
                Training / PublicTest / PrivateTest -> train / val / test.
  folder        ROOT/<label>/*.png|jpg|jpeg|bmp|pgm|tif|tiff, <label> a canonical name or synonym
                (happy, angry, sad, ...; case-insensitive). Or pre-split: ROOT/{train,val,test}/<label>/
                (Kaggle's image version of FER2013: train/ and test/). Images are taken as face
                crops: centre-cropped to a square, resized.
  CK+           ROOT/cohn-kanade-images/Sxxx/nnn/*.png and ROOT/Emotion/Sxxx/nnn/*_emotion.txt (one
                number: 0=neutral 1=anger 2=contempt 3=disgust 4=fear 5=happy 6=sadness 7=surprise).
                A labelled sequence gives its last `peak_frames` frames with its emotion and its
                first `neutral_frames` frames as neutral; unlabelled sequences are skipped. Contempt
                has no canonical class: dropped by default (contempt="drop"), or contempt="disgust"
                maps it to disgust. Faces are cropped like the app crops them (recognition
                normalisation: eyes level, 36 px apart, midpoint at (50, 32) of the 100 x 100 crop)
                from ROOT/Landmarks/Sxxx/nnn/*_landmarks.txt (68 points) when present, else from
                OpenCV's frontal-face Haar detector, else a centre square. groups = subject ids.
"""

from __future__ import annotations

import csv
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .labels import CANONICAL_LABELS, CKPLUS_CODES, FER2013_CODES, LabelError, canonical_label

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".tif", ".tiff")
SPLIT_NAMES = {"train": "train", "training": "train", "val": "val", "valid": "val", "validation": "val",
               "publictest": "val", "test": "test", "privatetest": "test"}
FER_SIDE = 48


class DatasetError(ValueError):
    """Input data that cannot be loaded; the message names the file and what was wrong."""


@dataclass
class FaceDataset:
    images: np.ndarray  # (N, S, S) uint8 grey
    labels: np.ndarray  # (N,) int64 indices into CANONICAL_LABELS
    usage: np.ndarray | None = None  # (N,) 'train' | 'val' | 'test' when the data defines a split
    groups: np.ndarray | None = None  # (N,) subject ids: splits keep each group in one part
    source: str = ""
    notes: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.labels)

    def subset(self, idx) -> "FaceDataset":
        idx = np.asarray(idx, dtype=np.int64)
        return FaceDataset(self.images[idx], self.labels[idx],
                           None if self.usage is None else self.usage[idx],
                           None if self.groups is None else self.groups[idx], self.source, dict(self.notes))

    def class_counts(self) -> dict[str, int]:
        counts = np.bincount(self.labels, minlength=len(CANONICAL_LABELS))
        return {name: int(n) for name, n in zip(CANONICAL_LABELS, counts)}


def resize_square(img: np.ndarray, size: int) -> np.ndarray:
    """Centre-crop a grey image to a square and resize it to size x size (uint8)."""
    import cv2

    h, w = img.shape[:2]
    s = min(h, w)
    y0, x0 = (h - s) // 2, (w - s) // 2
    img = img[y0:y0 + s, x0:x0 + s]
    if s == size:
        return np.ascontiguousarray(img)
    interp = cv2.INTER_AREA if s > size else cv2.INTER_LINEAR
    return cv2.resize(img, (size, size), interpolation=interp)


def read_grey(path: Path) -> np.ndarray:
    """A uint8 grey image; DatasetError when the file is not a readable image."""
    import cv2

    data = np.fromfile(str(path), dtype=np.uint8) if path.is_file() else np.zeros(0, np.uint8)
    img = cv2.imdecode(data, cv2.IMREAD_GRAYSCALE) if data.size else None
    if img is None:
        raise DatasetError(f"{path}: not a readable image")
    return img


def _finish(images, labels, source, usage=None, groups=None, notes=None) -> FaceDataset:
    if not labels:
        raise DatasetError(f"{source}: no labelled images found")
    return FaceDataset(np.stack(images).astype(np.uint8), np.asarray(labels, dtype=np.int64),
                       None if usage is None else np.asarray(usage), None if groups is None else np.asarray(groups),
                       source, notes or {})


# ---- FER2013 -----------------------------------------------------------------------------------


def load_fer2013(path, size: int = 100, limit: int | None = None) -> FaceDataset:
    """Kaggle's FER2013 CSV (see the module docstring); `limit` keeps the first rows only."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: no such file")
    images, labels, usage = [], [], []
    with open(path, newline="", encoding="utf-8-sig") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise DatasetError(f"{path}: empty file") from None
        cols = [h.strip().lower() for h in header]
        if "emotion" not in cols or "pixels" not in cols:
            raise DatasetError(f"{path}: line 1: header must have 'emotion' and 'pixels' columns "
                               f"(FER2013: emotion,pixels,Usage), got {header!r}")
        ie, ip = cols.index("emotion"), cols.index("pixels")
        iu = cols.index("usage") if "usage" in cols else None
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(cols):
                raise DatasetError(f"{path}: line {lineno}: {len(row)} fields, header has {len(cols)}")
            try:
                code = int(row[ie])
            except ValueError:
                raise DatasetError(f"{path}: line {lineno}: emotion {row[ie]!r} is not an integer 0-6") from None
            if code not in FER2013_CODES:
                raise DatasetError(f"{path}: line {lineno}: emotion {code} outside 0-6 "
                                   "(0=Angry 1=Disgust 2=Fear 3=Happy 4=Sad 5=Surprise 6=Neutral)")
            try:
                px = np.array(row[ip].split(), dtype=np.int64)
            except ValueError:
                raise DatasetError(f"{path}: line {lineno}: pixels must be space-separated integers") from None
            side = math.isqrt(px.size)
            if px.size == 0 or side * side != px.size:
                raise DatasetError(f"{path}: line {lineno}: {px.size} pixels is not a square image "
                                   f"(FER2013 has {FER_SIDE}x{FER_SIDE} = {FER_SIDE * FER_SIDE})")
            if px.min() < 0 or px.max() > 255:
                raise DatasetError(f"{path}: line {lineno}: pixel values must be 0-255")
            images.append(resize_square(px.astype(np.uint8).reshape(side, side), size))
            labels.append(CANONICAL_LABELS.index(FER2013_CODES[code]))
            if iu is not None:
                u = row[iu].strip().lower()
                if u not in SPLIT_NAMES:
                    raise DatasetError(f"{path}: line {lineno}: Usage {row[iu]!r} is not Training, PublicTest "
                                       "or PrivateTest")
                usage.append(SPLIT_NAMES[u])
            if limit is not None and len(labels) >= limit:
                break
    return _finish(images, labels, f"fer2013:{path}", usage if iu is not None else None)


# ---- folder per class ----------------------------------------------------------------------------


def _class_dirs(root: Path) -> list[tuple[Path, int]]:
    out, bad = [], []
    for d in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        try:
            out.append((d, CANONICAL_LABELS.index(canonical_label(d.name))))
        except LabelError:
            bad.append(d.name)
    if bad:
        raise DatasetError(f"{root}: folder name(s) {bad} are not expression labels; use "
                           f"{', '.join(CANONICAL_LABELS)} or a synonym (happy, angry, sad, surprised, ...)")
    return out


def load_folder(root, size: int = 100, limit_per_class: int | None = None) -> FaceDataset:
    """ROOT/<label>/images, or pre-split ROOT/{train,val,test}/<label>/images."""
    root = Path(root)
    if not root.is_dir():
        raise DatasetError(f"{root}: no such folder")
    subdirs = [p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")]
    if not subdirs:
        raise DatasetError(f"{root}: expected one sub-folder per expression (anger/, joy/, ...), found none")
    presplit = all(p.name.lower() in SPLIT_NAMES for p in subdirs)
    parts = [(p, SPLIT_NAMES[p.name.lower()]) for p in sorted(subdirs)] if presplit else [(root, None)]
    images, labels, usage = [], [], []
    for part, split in parts:
        for d, label in _class_dirs(part):
            files = sorted(p for p in d.rglob("*") if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
            if limit_per_class is not None:
                files = files[:limit_per_class]
            for p in files:
                images.append(resize_square(read_grey(p), size))
                labels.append(label)
                usage.append(split)
    return _finish(images, labels, f"folder:{root}", usage if presplit else None)


# ---- CK+ ------------------------------------------------------------------------------------------

_HAAR = None


def _eye_crop_matrix(right_eye: np.ndarray, left_eye: np.ndarray) -> np.ndarray:
    """recognition.features.normalize_face's similarity (eq. 1-4) from two eye centres (image px)."""
    from recognition.features.normalize import D_BAR_PX, EYES_MID_CROP_PX

    dx, dy = float(left_eye[0] - right_eye[0]), float(left_eye[1] - right_eye[1])
    d = math.hypot(dx, dy)
    if d < 1.0:
        raise DatasetError("degenerate eye landmarks")
    s = D_BAR_PX / d
    a, b = s * dx / d, s * dy / d
    mx, my = (right_eye[0] + left_eye[0]) / 2.0, (right_eye[1] + left_eye[1]) / 2.0
    return np.array([[a, b, EYES_MID_CROP_PX[0] - (a * mx + b * my)],
                     [-b, a, EYES_MID_CROP_PX[1] - (-b * mx + a * my)]])


def _read_landmarks68(path: Path) -> np.ndarray:
    try:
        pts = np.array([[float(v) for v in line.split()] for line in path.read_text().splitlines() if line.strip()])
    except ValueError:
        raise DatasetError(f"{path}: landmarks must be lines of 'x y' numbers") from None
    if pts.shape != (68, 2):
        raise DatasetError(f"{path}: expected 68 lines of 'x y', got shape {pts.shape}")
    return pts


def _face_crop(img: np.ndarray, landmarks: np.ndarray | None, size: int) -> tuple[np.ndarray, str]:
    """The normalised 100 x 100 crop (resized to size) and how it was found."""
    import cv2

    from recognition.features import make_crop

    if landmarks is not None:
        # 68-point convention: 36-41 the subject's right eye (image-left), 42-47 the left eye.
        # make_crop uses continuous pixel coordinates; CK+ landmarks are integer-centred pixels.
        m = _eye_crop_matrix(landmarks[36:42].mean(axis=0) + 0.5, landmarks[42:48].mean(axis=0) + 0.5)
        return resize_square(make_crop(img, m), size), "landmarks"
    global _HAAR
    if _HAAR is None:
        _HAAR = cv2.CascadeClassifier(cv2.data.haarcascades + "haarcascade_frontalface_default.xml")
    faces = _HAAR.detectMultiScale(img, scaleFactor=1.1, minNeighbors=5, minSize=(40, 40))
    if len(faces):
        x, y, w, h = max(faces, key=lambda f: f[2] * f[3])
        # The Haar box spans brows to chin; widen a little so it resembles the normalised crop.
        c = np.array([x + w / 2, y + h * 0.45])
        half = 0.6 * max(w, h)
        x0, y0 = int(round(c[0] - half)), int(round(c[1] - half))
        x1, y1 = int(round(c[0] + half)), int(round(c[1] + half))
        pad = max(0, -x0, -y0, x1 - img.shape[1], y1 - img.shape[0])
        if pad:
            img = cv2.copyMakeBorder(img, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
        return resize_square(img[y0 + pad:y1 + pad, x0 + pad:x1 + pad], size), "haar"
    return resize_square(img, size), "centre"


def _read_emotion(path: Path) -> int:
    text = path.read_text().strip()
    try:
        value = float(text)
    except ValueError:
        raise DatasetError(f"{path}: expected one number (CK+ emotion code 0-7), got {text[:40]!r}") from None
    code = int(round(value))
    if code != value or code not in CKPLUS_CODES:
        raise DatasetError(f"{path}: emotion code {text!r} is not one of 0-7 "
                           "(0=neutral 1=anger 2=contempt 3=disgust 4=fear 5=happy 6=sadness 7=surprise)")
    return code


def is_ckplus(root) -> bool:
    root = Path(root)
    return root.is_dir() and (root / "cohn-kanade-images").is_dir() and (root / "Emotion").is_dir()


def load_ckplus(root, size: int = 100, contempt: str = "drop", peak_frames: int = 3, neutral_frames: int = 1,
                log=None) -> FaceDataset:
    """The CK+ layout (see the module docstring)."""
    root = Path(root)
    if contempt not in ("drop", "disgust"):
        raise ValueError(f"contempt must be 'drop' or 'disgust', got {contempt!r}")
    images_root, emotion_root, lm_root = root / "cohn-kanade-images", root / "Emotion", root / "Landmarks"
    for d in (images_root, emotion_root):
        if not d.is_dir():
            raise DatasetError(f"{root}: not a CK+ folder: missing {d.name}/ (expected cohn-kanade-images/Sxxx/nnn/"
                               "*.png and Emotion/Sxxx/nnn/*_emotion.txt)")
    images, labels, groups = [], [], []
    how = {"landmarks": 0, "haar": 0, "centre": 0}
    dropped = 0
    files = sorted(emotion_root.glob("*/*/*_emotion.txt"))
    if not files:
        raise DatasetError(f"{emotion_root}: no Sxxx/nnn/*_emotion.txt files")
    for ef in files:
        subject, seq = ef.parent.parent.name, ef.parent.name
        code = _read_emotion(ef)
        name = CKPLUS_CODES[code]
        if name == "contempt":
            if contempt == "drop":
                dropped += 1
                continue
            name = "disgust"
        seq_dir = images_root / subject / seq
        frames = sorted(p for p in seq_dir.glob("*") if p.suffix.lower() in IMAGE_SUFFIXES) if seq_dir.is_dir() else []
        if not frames:
            raise DatasetError(f"{ef}: labels sequence {subject}/{seq} but {seq_dir} has no images")
        picks = [(p, name) for p in frames[-peak_frames:]]
        if name != "neutral":
            picks += [(p, "neutral") for p in frames[:min(neutral_frames, max(len(frames) - peak_frames, 0))]]
        for p, lab in picks:
            lmf = lm_root / subject / seq / f"{p.stem}_landmarks.txt"
            landmarks = _read_landmarks68(lmf) if lmf.is_file() else None
            crop, kind = _face_crop(read_grey(p), landmarks, size)
            how[kind] += 1
            images.append(crop)
            labels.append(CANONICAL_LABELS.index(lab))
            groups.append(subject)
    notes = {"crops": how, "contempt_sequences_dropped": dropped}
    if log is not None:
        log(f"CK+: {len(labels)} images from {len(files) - dropped} sequences; crops {how}; "
            f"{dropped} contempt sequences dropped")
    return _finish(images, labels, f"ck+:{root}", groups=groups, notes=notes)


# ---- dispatch and splitting ------------------------------------------------------------------------


def load_dataset(spec: str, size: int = 100, limit: int | None = None, seed: int = 0, log=None) -> FaceDataset:
    """'synthetic' / 'synthetic:N' (N per class), a .csv (FER2013), a CK+ root or a folder per class."""
    m = re.fullmatch(r"synthetic(?::(\d+))?", str(spec))
    if m:
        from .synthetic import make_synthetic

        return make_synthetic(int(m.group(1) or 40), seed=seed, size=size)
    p = Path(spec)
    if p.suffix.lower() == ".csv":
        return load_fer2013(p, size, limit)
    if is_ckplus(p):
        return load_ckplus(p, size, log=log)
    if p.is_dir():
        return load_folder(p, size, limit)
    raise DatasetError(f"{spec}: not 'synthetic', a FER2013 .csv, a CK+ folder or a folder per class")


def split_indices(ds: FaceDataset, fractions=(0.8, 0.1, 0.1), seed: int = 0) -> dict[str, np.ndarray]:
    """train / val / test indices: the data's own split when it has one (a missing val part is cut
    from train), else subject-disjoint when it has groups, else stratified per class; seeded."""
    rng = np.random.default_rng(seed)
    n = len(ds)
    f = np.asarray(fractions, dtype=np.float64) / float(sum(fractions))
    if ds.usage is not None:
        out = {k: np.flatnonzero(ds.usage == k) for k in ("train", "val", "test")}
        if len(out["val"]) == 0 and len(out["train"]):
            tr = rng.permutation(out["train"])
            k = int(round(len(tr) * f[1] / (f[0] + f[1])))
            out["val"], out["train"] = np.sort(tr[:k]), np.sort(tr[k:])
        return out
    parts = {"train": [], "val": [], "test": []}
    if ds.groups is not None and len(np.unique(ds.groups)) >= 3:
        g = rng.permutation(np.unique(ds.groups))
        cut = np.round(np.cumsum(f)[:2] * len(g)).astype(int)
        cut[0] = max(cut[0], 1)
        for name, gs in zip(parts, np.split(g, cut)):
            parts[name] = np.flatnonzero(np.isin(ds.groups, gs))
        return {k: np.asarray(v, dtype=np.int64) for k, v in parts.items()}
    for c in range(len(CANONICAL_LABELS)):
        idx = rng.permutation(np.flatnonzero(ds.labels == c))
        cut = np.round(np.cumsum(f)[:2] * len(idx)).astype(int)
        for name, part in zip(parts, np.split(idx, cut)):
            parts[name].extend(part.tolist())
    return {k: np.sort(np.asarray(v, dtype=np.int64)) for k, v in parts.items()}


if __name__ == "__main__":  # python -m training.cnn.datasets SPEC: summary of what would be loaded
    ds = load_dataset(sys.argv[1], log=print)
    print(ds.source, len(ds), ds.class_counts(), {k: len(v) for k, v in split_indices(ds).items()})
