"""Seed 001's character-side networks (item 5), small enough to train on CPU in a minute or two.

SharedHead (the seed's SCNN by transfer): face-api's convolutional layers are kept as they are —
their pooled output is the 256 `features` the app already computes for every frame — and the
fully connected layers are trained anew on character crops: FC6 (256 -> 64, ReLU) -> FC7 (64 ->
7). Because the conv layers are shared, a human frame and a character render pass through the
same function, and FC6 is a feature space both land in.

CharacterCNN (the seed's CCNN): a network trained from scratch on character crops only
(grey 64 x 64: colour would let it learn which character, not which expression): three conv +
max-pool stages, FC5 (128), FC6 (64), FC7 (7).

Both output (logits, fc6) and are trained with the same seeded loop.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn as nn

from recognition.canonical.labels import CANONICAL_LABELS

NUM_CLASSES = len(CANONICAL_LABELS)
FEATURE_DIM = 256
FC6_DIM = 64
CCNN_SIZE = 64


class SharedHead(nn.Module):
    def __init__(self, in_dim: int = FEATURE_DIM, hidden: int = FC6_DIM, dropout: float = 0.3):
        super().__init__()
        self.fc6 = nn.Linear(in_dim, hidden)
        self.drop = nn.Dropout(dropout)
        self.fc7 = nn.Linear(hidden, NUM_CLASSES)

    def forward(self, x):
        h = torch.relu(self.fc6(x))
        return self.fc7(self.drop(h)), h


class CharacterCNN(nn.Module):
    def __init__(self, dropout: float = 0.3):
        super().__init__()

        def stage(i, o):
            return nn.Sequential(nn.Conv2d(i, o, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2))

        self.conv = nn.Sequential(stage(1, 16), stage(16, 32), stage(32, 64))
        self.fc5 = nn.Linear(64 * (CCNN_SIZE // 8) ** 2, 128)
        self.fc6 = nn.Linear(128, FC6_DIM)
        self.drop = nn.Dropout(dropout)
        self.fc7 = nn.Linear(FC6_DIM, NUM_CLASSES)

    def forward(self, x):
        z = self.conv(x).flatten(1)
        z = self.drop(torch.relu(self.fc5(z)))
        h = torch.relu(self.fc6(z))
        return self.fc7(self.drop(h)), h


def ccnn_inputs(crops_rgb: np.ndarray) -> np.ndarray:
    """(N, 112, 112, 3) uint8 -> (N, 1, 64, 64) float32 grey in [0, 1] (area resize)."""
    grey = crops_rgb.astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32)
    n, s, _ = grey.shape
    # 112 -> 64 by area averaging over a 7/4 grid: resample with torch's adaptive average pool.
    t = torch.nn.functional.adaptive_avg_pool2d(torch.from_numpy(grey).unsqueeze(1), CCNN_SIZE)
    return (t / 255.0).numpy()


def train_classifier(model: nn.Module, x: np.ndarray, y: np.ndarray, epochs: int, seed: int, lr: float = 1e-3,
                     batch: int = 128, weight_decay: float = 1e-4, log=lambda s: None) -> nn.Module:
    """Adam on cross-entropy, seeded shuffles; returns the model in eval mode."""
    torch.manual_seed(seed)
    g = np.random.default_rng(seed)
    xt = torch.from_numpy(np.ascontiguousarray(x, np.float32))
    yt = torch.from_numpy(np.asarray(y, np.int64))
    opt = torch.optim.Adam(model.parameters(), lr=lr, weight_decay=weight_decay)
    loss_fn = nn.CrossEntropyLoss()
    for epoch in range(epochs):
        model.train()
        order = torch.from_numpy(g.permutation(len(yt)))
        total = 0.0
        for i in range(0, len(order), batch):
            idx = order[i:i + batch]
            opt.zero_grad()
            logits, _ = model(xt[idx])
            loss = loss_fn(logits, yt[idx])
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
        log(f"    epoch {epoch + 1}/{epochs}: loss {total / len(yt):.3f}")
    return model.eval()


def predict(model: nn.Module, x: np.ndarray, batch: int = 512) -> tuple[np.ndarray, np.ndarray]:
    """(probabilities (N, 7), fc6 (N, 64))."""
    model.eval()
    probs, feats = [], []
    with torch.no_grad():
        for i in range(0, len(x), batch):
            logits, h = model(torch.from_numpy(np.ascontiguousarray(x[i:i + batch], np.float32)))
            probs.append(torch.softmax(logits, 1).numpy())
            feats.append(h.numpy())
    return np.concatenate(probs), np.concatenate(feats)
