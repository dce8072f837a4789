"""training.cnn augmentation, configs / presets, CanonicalCNN and the r-CNN's handcrafted path."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from training.cnn.augment import augment
from training.cnn.config import PRESETS, CNNConfig, preset
from training.cnn.model import RCNN, CanonicalCNN, trunk_output_shape


def test_augment_shapes_and_determinism():
    x = torch.rand(6, 1, 100, 100)
    a = augment(x, 0.8, 0.2, True, torch.Generator().manual_seed(5))
    b = augment(x, 0.8, 0.2, True, torch.Generator().manual_seed(5))
    c = augment(x, 0.8, 0.2, True, torch.Generator().manual_seed(6))
    assert a.shape == x.shape and a.dtype == x.dtype
    assert torch.equal(a, b) and not torch.equal(a, c)
    assert float(a.min()) >= 0.0 and float(a.max()) <= 1.0


def test_augment_identity_and_flip():
    x = torch.rand(8, 1, 32, 40)
    same = augment(x, 1.0, 0.0, False, torch.Generator().manual_seed(0))
    assert torch.allclose(same, x, atol=1e-5)
    flipped = augment(x, 1.0, 0.0, True, torch.Generator().manual_seed(0))
    kinds = [torch.allclose(f, o, atol=1e-5) or torch.allclose(f, o.flip(-1), atol=1e-5) for f, o in zip(flipped, x)]
    assert all(kinds)
    n_flipped = sum(not torch.allclose(f, o, atol=1e-5) for f, o in zip(flipped, x))
    assert 0 < n_flipped < 8


def test_augment_aspect_changes_shape_of_content():
    x = torch.zeros(1, 1, 64, 64)
    x[..., 24:40, 24:40] = 1.0  # a centred square
    out = augment(x.repeat(16, 1, 1, 1), 1.0, 0.5, False, torch.Generator().manual_seed(1))
    widths = (out[:, 0, 32] > 0.5).sum(1).float()
    heights = (out[:, 0, :, 32] > 0.5).sum(1).float()
    assert float((widths / heights).max()) > 1.1 and float((widths / heights).min()) < 0.9


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_preset_output_shapes(name):
    cfg = preset(name)
    m = CanonicalCNN(cfg).eval()
    with torch.no_grad():
        x = torch.rand(2, 1, cfg.input_size, cfg.input_size)
        assert m(x).shape == (2, 7)
        if name in ("seed001", "seed002"):
            assert m.features(x).shape == (2, 512)  # the 512-d expression feature (FC6 / FC2)
    assert CNNConfig.from_dict(cfg.to_dict()) == cfg


def test_seed000_is_fig5_and_seed002_matches_table1():
    c0 = preset("seed000")
    assert c0.input_size == 100 and len(c0.conv) == 4 and sum(bool(s.pool_kernel) for s in c0.conv) == 3
    assert not c0.conv[3].pool_kernel and len(c0.fc) == 2  # conv 4 -> FC 1 -> FC 2 -> FC 3 (7)
    c2 = preset("seed002")
    m = CanonicalCNN(c2).eval()
    shapes, x = [], torch.zeros(1, 1, 224, 224)
    for layer in m.trunk.layers:
        x = layer(x)
        if isinstance(layer, (torch.nn.Conv2d, torch.nn.MaxPool2d)):
            shapes.append(tuple(x.shape[1:]))
    assert shapes == [(96, 56, 56), (96, 28, 28), (256, 28, 28), (256, 14, 14), (384, 14, 14), (384, 7, 7),
                      (384, 7, 7), (384, 3, 3)]
    assert [l.out_features for l in m.modules() if isinstance(l, torch.nn.Linear)] == [1024, 512, 7]
    assert trunk_output_shape(preset("seed001")) == (384, 3, 3)
    assert (c2.lr, c2.momentum, c2.weight_decay, c2.lr_step_epochs, c2.lr_gamma, c2.batch_size, c2.epochs,
            c2.split) == (0.01, 0.9, 5e-4, 10, 0.1, 50, 60, (0.8, 0.1, 0.1))


def test_config_rejects_unknown_fields():
    with pytest.raises(ValueError, match="unknown CNNConfig fields"):
        CNNConfig.from_dict({"nope": 1})
    with pytest.raises(ValueError, match="rcnn_zero_init"):
        preset("tiny", rcnn_zero_init="both")


def test_rcnn_handcrafted_path_starts_at_zero_and_freezes():
    cfg = preset("tiny")
    m = RCNN(cfg, handcrafted_dim=50)
    m.set_pca(np.zeros(50), np.eye(50, cfg.pca_dim))
    assert torch.count_nonzero(m.fc1_handcrafted.weight) == 0
    assert torch.count_nonzero(m.fc1_conv.weight) > 0
    m.eval()
    x = torch.rand(3, 1, 100, 100)
    with torch.no_grad():  # W_h = 0: the handcrafted input has no effect yet
        assert torch.equal(m(x, torch.zeros(3, 50)), m(x, torch.randn(3, 50)))
    m.train()
    opt = torch.optim.SGD([p for p in m.parameters() if p.requires_grad], lr=0.1)
    torch.nn.functional.cross_entropy(m(x, torch.randn(3, 50)), torch.tensor([0, 1, 2])).backward()
    opt.step()
    assert torch.count_nonzero(m.fc1_handcrafted.weight) > 0  # phase 1 trains W_h
    m.freeze_handcrafted()
    w = m.fc1_handcrafted.weight.detach().clone()
    opt = torch.optim.SGD([p for p in m.parameters() if p.requires_grad], lr=0.1, weight_decay=0.1)
    opt.zero_grad()
    torch.nn.functional.cross_entropy(m(x, torch.randn(3, 50)), torch.tensor([0, 1, 2])).backward()
    opt.step()
    assert torch.equal(m.fc1_handcrafted.weight, w) and not m.fc1_handcrafted.weight.requires_grad
    assert bool(m.handcrafted_frozen)
    literal = RCNN(preset("tiny", rcnn_zero_init="conv"), handcrafted_dim=50)
    assert torch.count_nonzero(literal.fc1_conv.weight) == 0 and torch.count_nonzero(literal.fc1_handcrafted.weight) > 0
