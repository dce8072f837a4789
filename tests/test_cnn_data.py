"""training.cnn labels, dataset loaders (FER2013 CSV, folder per class, CK+) and splits."""

import numpy as np
import pytest

cv2 = pytest.importorskip("cv2")

from training.cnn.datasets import (DatasetError, FaceDataset, load_ckplus, load_dataset, load_fer2013, load_folder,
                                   split_indices)
from training.cnn.labels import CANONICAL_LABELS, LabelError, canonical_label, label_index


def test_canonical_order_and_synonyms():
    assert CANONICAL_LABELS == ("anger", "disgust", "fear", "joy", "neutral", "sadness", "surprise")
    for syn, canon in {"happy": "joy", "angry": "anger", "sad": "sadness", "surprised": "surprise",
                       "fearful": "fear", "disgusted": "disgust", "Happy": "joy", " NEUTRAL ": "neutral"}.items():
        assert canonical_label(syn) == canon
    assert label_index("happy") == 3
    with pytest.raises(LabelError, match="contempt"):
        canonical_label("contempt")


def _fer_row(code, usage="Training", n=48 * 48, value=100):
    return f"{code},{' '.join([str(value)] * n)},{usage}\n"


def test_fer2013_loads_and_maps_labels(tmp_path):
    p = tmp_path / "fer2013.csv"
    p.write_text("emotion,pixels,Usage\n" + _fer_row(3) + _fer_row(4, "PublicTest") + _fer_row(6, "PrivateTest")
                 + _fer_row(0))
    ds = load_fer2013(p, size=100)
    assert ds.images.shape == (4, 100, 100) and ds.images.dtype == np.uint8
    assert [CANONICAL_LABELS[i] for i in ds.labels] == ["joy", "sadness", "neutral", "anger"]
    assert list(ds.usage) == ["train", "val", "test", "train"]
    sp = split_indices(ds)
    assert list(sp["train"]) == [0, 3] and list(sp["val"]) == [1] and list(sp["test"]) == [2]
    assert load_dataset(str(p), size=48).images.shape == (4, 48, 48)


@pytest.mark.parametrize("body, match", [
    ("emotion,image\n" + "3,1 2 3\n", "header must have 'emotion' and 'pixels'"),
    ("emotion,pixels,Usage\n" + _fer_row(7), "line 2: emotion 7 outside 0-6"),
    ("emotion,pixels,Usage\n" + _fer_row("x"), "line 2: emotion 'x' is not an integer"),
    ("emotion,pixels,Usage\n" + _fer_row(1) + _fer_row(1, n=2000), "line 3: 2000 pixels is not a square"),
    ("emotion,pixels,Usage\n" + _fer_row(1, value=300), "pixel values must be 0-255"),
    ("emotion,pixels,Usage\n" + "1,1 2 a 4,Training\n", "space-separated integers"),
    ("emotion,pixels,Usage\n" + _fer_row(1, usage="Holdout"), "Usage 'Holdout'"),
    ("emotion,pixels,Usage\n" + "1,1 2 3 4\n", "2 fields, header has 3"),
    ("", "empty file"),
    ("emotion,pixels,Usage\n", "no labelled images"),
])
def test_fer2013_malformed(tmp_path, body, match):
    p = tmp_path / "bad.csv"
    p.write_text(body)
    with pytest.raises(DatasetError, match=match):
        load_fer2013(p)


def _png(path, value=128, shape=(60, 80)):
    path.parent.mkdir(parents=True, exist_ok=True)
    img = np.full(shape, value, np.uint8)
    img[::7] = 255 - value
    cv2.imwrite(str(path), img)


def test_folder_per_class_with_synonyms_and_presplit(tmp_path):
    for name in ("happy", "Angry", "neutral"):
        for i in range(2):
            _png(tmp_path / "flat" / name / f"{i}.png")
    ds = load_folder(tmp_path / "flat", size=64)
    assert ds.images.shape == (6, 64, 64) and ds.usage is None
    assert ds.class_counts() == {"anger": 2, "disgust": 0, "fear": 0, "joy": 2, "neutral": 2, "sadness": 0,
                                 "surprise": 0}
    for split in ("train", "test"):
        for name in ("sad", "surprised"):
            _png(tmp_path / "split" / split / name / "a.jpg")
    ds = load_folder(tmp_path / "split")
    assert sorted(ds.usage) == ["test", "test", "train", "train"]
    sp = split_indices(ds)
    assert len(sp["test"]) == 2 and len(sp["train"]) + len(sp["val"]) == 2


def test_folder_malformed(tmp_path):
    _png(tmp_path / "a" / "joy" / "0.png")
    _png(tmp_path / "a" / "contempt" / "0.png")
    with pytest.raises(DatasetError, match=r"\['contempt'\] are not expression labels"):
        load_folder(tmp_path / "a")
    (tmp_path / "b" / "joy").mkdir(parents=True)
    (tmp_path / "b" / "joy" / "broken.png").write_bytes(b"not a png")
    with pytest.raises(DatasetError, match="broken.png: not a readable image"):
        load_folder(tmp_path / "b")
    (tmp_path / "c").mkdir()
    with pytest.raises(DatasetError, match="one sub-folder per expression"):
        load_folder(tmp_path / "c")
    with pytest.raises(DatasetError, match="not 'synthetic', a FER2013"):
        load_dataset(str(tmp_path / "missing"))


def _ck_sequence(root, subject, seq, n_frames, code, landmarks=False):
    for i in range(1, n_frames + 1):
        stem = f"{subject}_{seq}_{i:08d}"
        _png(root / "cohn-kanade-images" / subject / seq / f"{stem}.png", value=40 + 10 * i, shape=(490, 640))
        if landmarks:
            pts = np.zeros((68, 2))
            pts[36:42] = (280.0, 220.0)
            pts[42:48] = (360.0, 220.0)
            p = root / "Landmarks" / subject / seq / f"{stem}_landmarks.txt"
            p.parent.mkdir(parents=True, exist_ok=True)
            p.write_text("".join(f"   {x:.7e}   {y:.7e}\n" for x, y in pts))
    if code is not None:
        e = root / "Emotion" / subject / seq / f"{subject}_{seq}_{n_frames:08d}_emotion.txt"
        e.parent.mkdir(parents=True, exist_ok=True)
        e.write_text(f"   {float(code):.7e}\n")


def test_ckplus_layout(tmp_path):
    _ck_sequence(tmp_path, "S005", "001", 6, 5, landmarks=True)  # happy
    _ck_sequence(tmp_path, "S010", "002", 5, 2)  # contempt
    _ck_sequence(tmp_path, "S011", "001", 4, 7)  # surprise
    _ck_sequence(tmp_path, "S011", "002", 4, None)  # unlabelled: skipped
    ds = load_ckplus(tmp_path)
    # 3 peak frames + 1 neutral per kept sequence; contempt dropped.
    assert ds.images.shape == (8, 100, 100)
    assert ds.class_counts()["joy"] == 3 and ds.class_counts()["surprise"] == 3 and ds.class_counts()["neutral"] == 2
    assert sorted(set(ds.groups)) == ["S005", "S011"]
    assert ds.notes["crops"]["landmarks"] == 4 and ds.notes["contempt_sequences_dropped"] == 1
    ds2 = load_ckplus(tmp_path, contempt="disgust")
    assert ds2.class_counts()["disgust"] == 3
    assert load_dataset(str(tmp_path)).source.startswith("ck+")


def test_ckplus_malformed(tmp_path):
    _ck_sequence(tmp_path, "S005", "001", 3, 9)
    with pytest.raises(DatasetError, match="emotion code .* is not one of 0-7"):
        load_ckplus(tmp_path)
    bad = tmp_path / "Emotion" / "S005" / "001" / "S005_001_00000003_emotion.txt"
    bad.write_text("happy")
    with pytest.raises(DatasetError, match="expected one number"):
        load_ckplus(tmp_path)
    bad.write_text("5")
    (tmp_path / "Emotion" / "S006" / "001").mkdir(parents=True)
    (tmp_path / "Emotion" / "S006" / "001" / "S006_001_00000009_emotion.txt").write_text("1")
    with pytest.raises(DatasetError, match="has no images"):
        load_ckplus(tmp_path)
    (tmp_path / "only_images" / "cohn-kanade-images").mkdir(parents=True)
    with pytest.raises(DatasetError, match="missing Emotion/"):
        load_ckplus(tmp_path / "only_images")


def test_stratified_and_group_splits():
    labels = np.repeat(np.arange(7), 20)
    ds = FaceDataset(np.zeros((140, 4, 4), np.uint8), labels)
    sp = split_indices(ds, (0.8, 0.1, 0.1), seed=3)
    allidx = np.concatenate(list(sp.values()))
    assert len(allidx) == 140 and len(np.unique(allidx)) == 140
    assert [len(v) for v in sp.values()] == [112, 14, 14]
    assert np.all(np.bincount(labels[sp["val"]], minlength=7) == 2)
    assert all(np.array_equal(sp[k], split_indices(ds, seed=3)[k]) for k in sp)
    ds.groups = np.array([f"S{i % 10}" for i in range(140)])
    sp = split_indices(ds, seed=0)
    parts = [set(ds.groups[v]) for v in sp.values()]
    assert not (parts[0] & parts[1]) and not (parts[0] & parts[2]) and not (parts[1] & parts[2])
