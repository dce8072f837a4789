"""Configuration of the semantic deep face model: one dataclass for data, model and training.

Every checkpoint stores the ``VAEConfig`` it was trained with (``asdict``), so a checkpoint is
self-describing: ``VAEConfig.from_dict(ckpt["config"])`` rebuilds the exact network.

Presets:
    seed     the sizes of the source document (n_id = 32, n_exp = 256, four residual layers per
             encoder); the default model is trained with it.
    browser  a smaller network for running in the browser (a fraction of the weights).
    tiny     a few seconds on CPU: the CI smoke run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace


@dataclass(frozen=True)
class VAEConfig:
    # ---- model -------------------------------------------------------------------------------
    n_id: int = 32  # identity code size; the identity encoder's residual layers are this wide
    n_exp: int = 256  # expression code size; the expression encoder's residual layers are this wide
    id_blocks: int = 4  # residual blocks in the identity encoder
    exp_blocks: int = 4  # residual blocks in the expression encoder
    decoder_hidden: tuple[int, ...] = (256, 512)  # widths of the decoder's hidden layers
    decoder_blocks: int = 0  # residual blocks after each decoder hidden layer (0: plain FC)
    leaky_slope: float = 0.2  # negative slope of every leaky ReLU
    # ---- landmark model (2D landmarks → expression code) -----------------------------------------
    landmark_hidden: int = 512  # width of the landmark model's residual layers
    landmark_blocks: int = 3  # residual blocks in the landmark model
    # ---- losses / optimisation -------------------------------------------------------------------
    kl_id: float = 1e-5  # weight of KL(q(z_id) || N(0, I)) (summed over the code, mean over the batch)
    kl_exp: float = 1e-6  # weight of KL(q(z_exp) || N(0, I))
    lr: float = 1e-3  # Adam learning rate, fixed for the whole run (as in the source document)
    batch_size: int = 256
    epochs: int = 150  # passes over the training meshes for the face model
    landmark_epochs: int = 20  # passes for the landmark model (identity encoder + decoder frozen)
    landmark_code_weight: float = 1.0  # L1 on the expression code (target: μ of the trained encoder)
    landmark_geom_weight: float = 1.0  # L1 on the decoded geometry (cm)
    landmark_noise: float = 0.005  # std of Gaussian noise added to normalised landmarks in training
    landmark_max_rotation_deg: float = 10.0  # random head rotation (yaw/pitch/roll) before projection
    # ---- data (synthetic generator; ignored when training on an imported dataset) ----------------
    train_identities: int = 4000  # identities the model and the linear baseline are fitted to
    test_identities: int = 40  # held-out identities, only used by evaluation
    expressions_per_identity: int = 3  # expression meshes per identity (besides its neutral)
    seed: int = 0  # one seed for data generation, initialisation, batching and sampling
    # ---- bookkeeping -----------------------------------------------------------------------------
    preset: str = "seed"  # name of the preset this config started from (informational)
    notes: dict = field(default_factory=dict)  # free-form (e.g. the dataset a model was trained on)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["decoder_hidden"] = list(self.decoder_hidden)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "VAEConfig":
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"unknown VAEConfig fields: {sorted(unknown)}")
        d = dict(d)
        if "decoder_hidden" in d:
            d["decoder_hidden"] = tuple(d["decoder_hidden"])
        return cls(**d)

    def with_overrides(self, **kw) -> "VAEConfig":
        return replace(self, **kw)


PRESETS: dict[str, VAEConfig] = {
    "seed": VAEConfig(preset="seed"),
    "browser": VAEConfig(
        preset="browser",
        n_id=16,
        n_exp=64,
        id_blocks=2,
        exp_blocks=2,
        decoder_hidden=(128, 256),
        landmark_hidden=256,
        landmark_blocks=2,
    ),
    "tiny": VAEConfig(
        preset="tiny",
        n_id=8,
        n_exp=16,
        id_blocks=1,
        exp_blocks=1,
        decoder_hidden=(64,),
        decoder_blocks=1,
        landmark_hidden=64,
        landmark_blocks=1,
        batch_size=32,
        lr=2e-3,
        epochs=40,
        landmark_epochs=10,
        train_identities=10,
        test_identities=3,
        expressions_per_identity=12,
        landmark_max_rotation_deg=0.0,
    ),
}


def preset(name: str, **overrides) -> VAEConfig:
    try:
        base = PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; choose one of {sorted(PRESETS)}") from None
    return replace(base, **overrides) if overrides else base
