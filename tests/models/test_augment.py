"""The band's physics as augmentation: each transform does what its physics says, and training uses it."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from model_export.augment import PHYSICS, Augment, augment_batch, parse_augment
from telefmg.errors import TeleFMGError


def _batch(b=4, t=3, rows=4, cols=7, seed=0):
    return torch.rand(b, t, rows, cols, generator=torch.Generator().manual_seed(seed)) + 0.5


def test_rotation_by_whole_sensors_is_a_circular_shift_and_halfway_interpolates():
    x = _batch(b=1)
    gen = torch.Generator().manual_seed(0)
    from model_export.augment import _shift_columns

    one = _shift_columns(x, torch.tensor([1.0]), circular=True)
    assert torch.allclose(one, torch.roll(x, 1, dims=-1))
    half = _shift_columns(x, torch.tensor([0.5]), circular=True)
    assert torch.allclose(half, 0.5 * (x + torch.roll(x, 1, dims=-1)))
    flat = _shift_columns(x, torch.tensor([1.0]), circular=False)
    assert torch.allclose(flat[..., 1:], x[..., :-1]) and torch.allclose(flat[..., 0], x[..., 0])
    # a rotated band keeps its total load (circular, linear interpolation)
    rot = augment_batch(x, Augment(rotation_deg=20.0), torch.ones(28), gen)
    assert torch.allclose(rot[:, :, :2].sum(-1), x[:, :, :2].sum(-1), atol=1e-5)
    assert not torch.allclose(rot, x)


def test_tension_is_one_gain_per_band_and_contact_one_per_sensor():
    x = _batch()
    gen = torch.Generator().manual_seed(1)
    out = augment_batch(x, Augment(tension_sd=0.2), torch.ones(28), gen)
    ratio = out / x
    for band in (slice(0, 2), slice(2, 4)):
        r = ratio[:, :, band]
        assert torch.allclose(r, r[:, :1, :1, :1].expand_as(r), atol=1e-5)  # one gain for the band
    assert not torch.allclose(ratio[:, 0, 0, 0], ratio[:, 0, 2, 0])  # the two bands differ
    out = augment_batch(x, Augment(contact_sd=0.2), torch.ones(28), gen)
    ratio = out / x
    assert torch.allclose(ratio, ratio[:, :1].expand_as(ratio), atol=1e-5)  # constant over the chunk
    assert ratio[0, 0].std() > 0.05  # differs from sensor to sensor


def test_dropout_zeroes_sensors_for_the_whole_chunk_and_baseline_error_is_an_offset():
    x = _batch(b=64)
    gen = torch.Generator().manual_seed(2)
    out = augment_batch(x, Augment(dropout=0.25), torch.ones(28), gen)
    dead = out[:, 0] == 0
    assert 0.15 < dead.float().mean() < 0.35
    assert torch.equal(out == 0, dead[:, None].expand_as(out))
    spread = torch.full((28,), 3.0)
    out = augment_batch(x, Augment(baseline_sd=0.5), spread, gen)
    offset = out - x
    assert torch.allclose(offset, offset[:, :1].expand_as(offset), atol=1e-5)
    assert 1.0 < float(offset[:, 0].std()) < 2.0  # 0.5 spreads of 3


def test_parse_augment_names_the_bad_key_and_the_fix():
    assert parse_augment("physics") == PHYSICS
    assert parse_augment("none").active is False
    a = parse_augment("rotation=5,dropout=0.1", circular=False, bands=1)
    assert (a.rotation_deg, a.dropout, a.circular, a.bands) == (5.0, 0.1, False, 1)
    with pytest.raises(TeleFMGError, match="unknown augmentation 'twist'.*physics"):
        parse_augment("twist=3")
    with pytest.raises(TeleFMGError, match="needs a number"):
        parse_augment("dropout=1.5")
    with pytest.raises(TeleFMGError, match="needs a number"):
        parse_augment("rotation=abc")


def test_training_with_physics_augmentation_runs_and_is_seeded():
    from model_export.config import TrainConfig
    from model_export.data import Normalizer, Session
    from model_export.registry import build_model, default_config
    from model_export.train import train_model

    rng = np.random.default_rng(0)
    sessions = []
    for i in range(3):
        x = rng.gamma(2.0, 50.0, size=(400, 4, 7)).astype(np.float32)
        y = (x.reshape(400, -1)[:, :10] * 0.2).astype(np.float32)
        sessions.append(Session(f"s{i}", "u", x, y))
    train, val = sessions[:-1], sessions[-1:]
    norm = Normalizer.fit(train)
    cfg = default_config("fcnn")
    losses = []
    for aug in (PHYSICS.as_dict(), PHYSICS.as_dict(), {}):
        tcfg = TrainConfig(epochs=1, max_steps_per_epoch=5, augment=aug)
        res = train_model(build_model(cfg, 0), cfg, tcfg, train, val, norm, progress=False)
        losses.append(res["history"][0]["train_loss"])
    assert losses[0] == losses[1]  # the same seed, the same donnings drawn
    assert losses[0] != losses[2] and np.isfinite(losses).all()
