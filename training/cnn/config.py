"""Configuration of the canonical-expression CNN and the r-CNN: one frozen dataclass.

Every checkpoint stores its ``CNNConfig`` (``to_dict``); ``CNNConfig.from_dict`` rebuilds the exact
network, so a checkpoint is self-describing.

Presets (``preset(name)``):
    seed000  Fig. 5 of seed 000: 4 conv, 3 max-pool (after conv 1-3), conv-4 output -> FC -> FC -> 7,
             on the 100 x 100 normalised grey crop. The seed gives the layer sequence only; the
             channel counts, kernel sizes and FC widths here are ours (sized for the browser, ~2.5 M
             weights). The default for training on real data.
    seed002  Table 1 of seed 002 (§3.1): CONV1 7x7/4 96, POOL1 3x3/2, CONV2 5x5/1 256, POOL2 3x3/2,
             CONV3 3x3/1 384, POOL3 3x3/2, CONV4 3x3/1 384, POOL4 3x3/2 -> FC 1024 -> 512 -> 7, input
             224 x 224 (56 x 56 after CONV1 implies 224; the paper resizes to 256 and presumably
             crops). The table lists CONV4's output as 3x3x384, which a 3x3/1 conv of a 7x7 map
             cannot give; we pad CONV4 (7x7) and let POOL4 (no padding) make the 3x3x384 that the
             table gives for POOL4, so FC1 sees 3 * 3 * 384 = 3456 values.
    seed001  DeepExpr's human CNN (HCNN, seed 001 slides): CONV1-POOL1 ... CONV4-POOL4, FC5 1024,
             FC6 512, FC7 7, on 256 x 256 faces. The slides give no kernel sizes or channel counts;
             we use seed 002's Table 1 stack (seed 002 builds on DeepExpr), which at 256 x 256 also
             ends in 3 x 3 x 384.
    tiny     a few seconds per epoch on two CPU cores: the CI smoke run and the tests.

Training defaults are seed 002 §3.1: SGD, momentum 0.9, weight decay 5e-4, lr 0.01 divided by 10
every 10 epochs, batch 50, 60 epochs, train/val/test split 8:1:1.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace


@dataclass(frozen=True)
class ConvStage:
    """One convolution (+ ReLU, optional batch norm) and an optional max-pool after it."""

    channels: int  # output channels
    kernel: int  # square kernel side
    stride: int = 1
    padding: int = 0
    pool_kernel: int = 0  # 0: no max-pool after this conv
    pool_stride: int = 0  # 0: same as pool_kernel
    pool_padding: int = 0


@dataclass(frozen=True)
class CNNConfig:
    # ---- input -----------------------------------------------------------------------------------
    input_size: int = 100  # side of the square grey input; 100 = the normalised crop (seed 000 [0058])
    input_mean: float = 0.5  # the network subtracts this from pixels in [0, 1] ...
    input_std: float = 0.25  # ... and divides by this (inside the graph, so ONNX takes [0, 1] pixels)
    # ---- network (Fig. 5 by default; see the presets) ----------------------------------------------
    conv: tuple[ConvStage, ...] = (
        ConvStage(32, 5, 1, 2, pool_kernel=2),  # conv 1 (506) + max-pool 1 (508): 100 -> 50
        ConvStage(64, 5, 1, 2, pool_kernel=2),  # conv 2 (510) + max-pool 2 (512): 50 -> 25
        ConvStage(96, 3, 1, 1, pool_kernel=2),  # conv 3 (514) + max-pool 3 (516): 25 -> 12
        ConvStage(64, 3, 1, 1),  # conv 4 (518), no pool: 12 x 12 x 64 into the FC layers
    )
    fc: tuple[int, ...] = (256, 128)  # hidden FC widths (FC 1 520, FC 2 522); FC 3 (524) has 7 outputs
    batch_norm: bool = False  # batch norm after every conv (not in the seeds; helps tiny nets train fast)
    dropout: float = 0.5  # dropout before every hidden FC layer in training
    # ---- augmentation (seed 000 [0062]: crop, horizontal flip, aspect-ratio perturbation) ------------
    aug_crop_min: float = 0.85  # random crop keeps this fraction of the side or more (1 = no crop)
    aug_flip: bool = True  # horizontal flip with probability 1/2
    aug_aspect: float = 0.1  # aspect ratio multiplied by a factor in [1/(1+a), 1+a] (log-uniform)
    # ---- optimisation (seed 002 §3.1) ----------------------------------------------------------------
    epochs: int = 60
    batch_size: int = 50
    lr: float = 0.01
    momentum: float = 0.9
    weight_decay: float = 5e-4
    lr_step_epochs: int = 10  # lr is multiplied by lr_gamma every this many epochs
    lr_gamma: float = 0.1
    split: tuple[float, float, float] = (0.8, 0.1, 0.1)  # train / val / test, when the data has no split
    seed: int = 0  # data split, initialisation, augmentation and batch order
    # ---- r-CNN (Fig. 6, [0060]-[0064]) ----------------------------------------------------------------
    handcrafted_blocks: tuple[str, ...] = ("hog", "lbp")  # recognition.features blocks from the crop
    pca_dim: int = 128  # handcrafted features -> this many whitened principal components ([0060])
    pca_fit_max: int = 4000  # PCA is fitted on at most this many training images
    fusion_hidden: int = 256  # width of the fusion FC layer (1) 616; FC (2) 618 has the 7 outputs
    rcnn_zero_init: str = "handcrafted"  # the FC-1 weight block that starts at zero: handcrafted|conv
    rcnn_phase1_epochs: int = 30  # phase 1 at most this long: all weights train, W_h from zero ...
    rcnn_patience: int = 3  # ... and ends ("convergence") after this many epochs without val-loss gain
    rcnn_phase2_epochs: int = 10  # phase 2: W_h frozen, everything else trains on
    # ---- bookkeeping ----------------------------------------------------------------------------
    preset: str = "seed000"  # name of the preset this config started from (informational)
    notes: dict = field(default_factory=dict)  # free-form (e.g. the dataset a model was trained on)

    def __post_init__(self):
        if not self.conv:
            raise ValueError("conv needs at least one stage")
        if not 0 < self.aug_crop_min <= 1:
            raise ValueError(f"aug_crop_min must be in (0, 1], got {self.aug_crop_min}")
        if self.aug_aspect < 0:
            raise ValueError(f"aug_aspect must be >= 0, got {self.aug_aspect}")
        if len(self.split) != 3 or any(s < 0 for s in self.split) or self.split[0] <= 0:
            raise ValueError(f"split must be three non-negative fractions with train > 0, got {self.split}")
        if self.rcnn_zero_init not in ("handcrafted", "conv"):
            raise ValueError(f"rcnn_zero_init must be 'handcrafted' or 'conv', got {self.rcnn_zero_init!r}")

    def to_dict(self) -> dict:
        d = asdict(self)
        d["conv"] = [asdict(c) for c in self.conv]
        for k in ("fc", "split", "handcrafted_blocks"):
            d[k] = list(d[k])
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "CNNConfig":
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"unknown CNNConfig fields: {sorted(unknown)}")
        d = dict(d)
        if "conv" in d:
            d["conv"] = tuple(c if isinstance(c, ConvStage) else ConvStage(**c) for c in d["conv"])
        for k in ("fc", "split", "handcrafted_blocks"):
            if k in d:
                d[k] = tuple(d[k])
        return cls(**d)

    def with_overrides(self, **kw) -> "CNNConfig":
        return replace(self, **kw)


_TABLE1 = (  # seed 002 Table 1 (see the module docstring for CONV4 / POOL4)
    ConvStage(96, 7, 4, 2, pool_kernel=3, pool_stride=2, pool_padding=1),  # 224 -> 56 -> 28
    ConvStage(256, 5, 1, 2, pool_kernel=3, pool_stride=2, pool_padding=1),  # 28 -> 14
    ConvStage(384, 3, 1, 1, pool_kernel=3, pool_stride=2, pool_padding=1),  # 14 -> 7
    ConvStage(384, 3, 1, 1, pool_kernel=3, pool_stride=2, pool_padding=0),  # 7 -> 7 -> 3
)

PRESETS: dict[str, CNNConfig] = {
    "seed000": CNNConfig(preset="seed000"),
    "seed002": CNNConfig(preset="seed002", input_size=224, conv=_TABLE1, fc=(1024, 512)),
    "seed001": CNNConfig(preset="seed001", input_size=256, conv=_TABLE1, fc=(1024, 512)),
    "tiny": CNNConfig(
        preset="tiny",
        conv=(
            ConvStage(8, 5, 2, 2, pool_kernel=2),  # 100 -> 50 -> 25
            ConvStage(16, 3, 1, 1, pool_kernel=2),  # 25 -> 12
            ConvStage(16, 3, 1, 1, pool_kernel=2),  # 12 -> 6
            ConvStage(16, 3, 1, 1),  # 6 x 6 x 16
        ),
        fc=(32, 32),
        batch_norm=True,
        dropout=0.0,
        aug_crop_min=0.92,  # milder than the default: the smoke set is small and already jittered
        aug_aspect=0.05,
        epochs=10,
        batch_size=32,
        lr=0.02,
        lr_step_epochs=8,
        pca_dim=16,
        pca_fit_max=500,
        fusion_hidden=32,
        rcnn_phase1_epochs=4,
        rcnn_patience=2,
        rcnn_phase2_epochs=2,
    ),
}


def preset(name: str, **overrides) -> CNNConfig:
    """A preset by name, optionally with fields replaced."""
    try:
        base = PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; choose one of {sorted(PRESETS)}") from None
    return replace(base, **overrides) if overrides else base
