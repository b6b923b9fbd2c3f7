"""The pose-lag measure behind `pose_lag_ms` in make bench."""

import numpy as np
import pytest

from research.lag import pose_lag_ms


def test_pose_lag_finds_a_known_delay_to_a_fraction_of_a_frame():
    rate = 100.0
    t = np.arange(0, 60, 1 / rate)
    rng = np.random.default_rng(0)
    truth = np.stack(
        [30 + 20 * np.sin(2 * np.pi * f * t + ph) for f, ph in zip(rng.uniform(0.2, 1.0, 5), rng.uniform(0, 6, 5))], 1
    )
    for delay_ms in (0.0, 30.0, 125.0):
        pred = np.stack([np.interp(t - delay_ms / 1e3, t, truth[:, j]) for j in range(5)], 1)
        pred += rng.normal(0, 1.0, pred.shape)
        assert pose_lag_ms(pred, truth, rate) == pytest.approx(delay_ms, abs=3.0)
    early = np.roll(truth, -5, axis=0)  # a prediction ahead of the truth has a negative lag
    assert pose_lag_ms(early[:-5], truth[:-5], rate) == pytest.approx(-50.0, abs=3.0)


def test_pose_lag_refuses_mismatched_or_still_inputs():
    with pytest.raises(ValueError, match="must both be"):
        pose_lag_ms(np.zeros((10, 2)), np.zeros((10, 3)), 40)
    with pytest.raises(ValueError, match="no joint moves"):
        pose_lag_ms(np.zeros((100, 2)), np.full((100, 2), 5.0), 40)


def test_label_lead_pairs_each_frame_with_the_later_label_and_undoes_a_glove_delay():
    """A glove that reports the hand 150 ms late teaches a model that lag; trained with the glove's
    delay as label lead, the same model answers for the hand's pose now."""
    from model_export.config import TrainConfig
    from model_export.data import Normalizer, Session
    from model_export.registry import build_model, default_config
    from model_export.train import lead_labels, predict, train_model

    rate, delay = 100.0, 15  # frames: 150 ms
    rng = np.random.default_rng(1)
    mix = rng.normal(size=(10, 28))

    def session(seed):
        t = np.arange(0, 40, 1 / rate)
        r = np.random.default_rng(seed)
        truth = np.stack(
            [30 + 20 * np.sin(2 * np.pi * r.uniform(0.3, 1.2) * t + r.uniform(0, 6)) for _ in range(10)], 1
        )
        x = (truth @ mix / 30 + r.normal(0, 0.05, (len(t), 28))).reshape(-1, 4, 7)
        glove = np.concatenate([np.repeat(truth[:1], delay, 0), truth[:-delay]])
        return Session(f"s{seed}", "u", x.astype(np.float32), glove.astype(np.float32), rate), truth

    (a, _), (b, _), (test, truth) = session(0), session(1), session(2)
    led = lead_labels([a], delay / rate)[0]
    assert len(led) == len(a) - delay and np.array_equal(led.y, a.y[delay:]) and np.array_equal(led.x, a.x[:-delay])
    cfg = default_config("tcn")
    cfg.kernel, cfg.dilations, cfg.tcn_channels = 4, (1, 2, 4), 16
    lags = {}
    for lead_s in (0.0, delay / rate):
        model = build_model(cfg, 0)
        tcfg = TrainConfig(epochs=10, max_steps_per_epoch=80, noise_std=0.0, label_lead_s=lead_s, patience=10)
        norm = Normalizer.fit([a])
        train_model(model, cfg, tcfg, [a], [b], norm, progress=False)
        pred = norm.y_inverse(predict(model, cfg, norm.x(test.x)))
        lags[lead_s] = pose_lag_ms(pred[50:], truth[50:], rate)
    assert lags[0.0] > 40.0  # the glove's lag, learnt (in part: the field is 22 frames)
    assert abs(lags[delay / rate]) < 15.0 and lags[0.0] - lags[delay / rate] > 35.0
