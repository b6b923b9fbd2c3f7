"""Unsupervised donning adaptation: a donning's per-cell gain and offset are gone after its first-minute
standardisation, AdaBN re-estimates the statistics and moves no weight, an adapting model keeps its
adaptation through save, load and ONNX, and the live runner (no torch) gives the offline answers once
the first minute is read, holds them through a long fist, and survives a dead cell."""

import dataclasses

import numpy as np
import pytest
import torch
from models.donning_data import RATE
from models.donning_data import synthetic_donning as _donning

from model_export.config import TrainConfig
from model_export.donning import ADAPT_S, adabn, donning_stats, standardise
from model_export.trained import TrainedModel
from telefmg.errors import TeleFMGError
from telefmg.inference import make_runner
from telefmg.inference.donning import DonningAdapter


def test_a_donnings_gain_and_offset_are_gone_after_its_first_minute_standardisation():
    a = _donning(1)
    x = a.x.reshape(len(a), -1)
    gain, offset = np.linspace(0.6, 1.8, 28), np.linspace(-200, 300, 28)
    b = (x * gain + offset).reshape(a.x.shape)
    za = standardise(a.x, donning_stats(a.x, RATE))
    zb = standardise(b, donning_stats(b, RATE))
    assert donning_stats(a.x, RATE).frames == int(ADAPT_S * RATE)
    np.testing.assert_allclose(za, zb, atol=1e-3)


def test_a_dead_cell_reads_zero_not_noise_blown_up():
    s = _donning(2, dead=5)
    z = standardise(s.x, donning_stats(s.x, RATE)).reshape(len(s), -1)
    assert np.all(np.isfinite(z)) and np.abs(z[:, 5]).max() == 0.0


@pytest.mark.slow
def test_on_the_emulator_the_live_adaptation_reads_an_unseen_user_the_same_however_the_band_sits(tmp_path):
    """The live path (ONNX through make_runner, no torch) on an unseen virtual user, as the emulator
    reads it and with each cell's gain and offset changed as a new donning would (0.6..1.6, half a
    spread): after the first minute the adapted model gives the same angles, the plain one does not.
    (Whether it is also more accurate is the ladder's question: with this small a model it is not,
    docs/RESULTS.md.)"""
    from hil_sim.dataset import generate_dataset
    from model_export.data import load_recordings

    train = load_recordings([generate_dataset(tmp_path / "t", "train", sessions=3, minutes=1.5, seed=0)])
    (new,) = load_recordings([generate_dataset(tmp_path / "n", "pop105", sessions=1, minutes=1.5, seed=7)])
    flat = new.x.reshape(len(new), -1)
    rng = np.random.default_rng(3)
    gain, offset = rng.uniform(0.6, 1.6, flat.shape[1]), rng.normal(0, 0.5, flat.shape[1]) * flat.std(0)
    moved = (flat * gain + offset).reshape(new.x.shape).astype(np.float32)
    tcfg = TrainConfig(epochs=2, max_steps_per_epoch=30, seed=0)  # how well it reads is not the question
    after = int(ADAPT_S * RATE)
    changes = {}
    for name, adapt in (("plain", None), ("adapted", "donning")):
        runner = make_runner(
            TrainedModel.fit("fcnn", train, [], tcfg, adaptation=adapt).export(tmp_path / name, name)["window"]
        )
        as_is = np.array([runner.step(f) for f in new.x])
        runner.reset()
        resat = np.array([runner.step(f) for f in moved])
        changes[name] = float(np.abs(resat - as_is)[after:].mean())
        if adapt:
            assert runner.state.startswith("adapted to this donning")
    print(changes)
    assert changes["adapted"] < 0.01 and changes["plain"] > 0.3, changes


def test_adabn_re_estimates_the_statistics_and_moves_no_weight():
    s = _donning(3)
    model = TrainedModel.new("tcn", [s], seed=0)
    before = {k: v.clone() for k, v in model.net.state_dict().items()}
    net, norm = adabn(model.net, model.config, model.norm, s.x[:2400] * 1.5 + 40, RATE)
    after = net.state_dict()
    moved = [k for k in before if "running_mean" in k and not torch.equal(before[k], after[k])]
    assert moved, "no batch-norm statistics were re-estimated"
    weights = [k for k in before if "running" not in k and "num_batches" not in k]
    assert all(torch.equal(before[k], after[k]) for k in weights)
    assert all(torch.equal(before[k], v) for k, v in model.net.state_dict().items())  # the model is untouched
    assert not np.allclose(norm.x_mean, model.norm.x_mean)


def test_an_unknown_adaptation_is_refused_with_the_choices():
    with pytest.raises(TeleFMGError, match="choose none, donning, adabn, film, coral"):
        TrainedModel.new("fcnn", [_donning(4)], adaptation="dann")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    train = [_donning(k) for k in range(3)]
    model = TrainedModel.fit("tcn", train, [], TrainConfig(epochs=1, max_steps_per_epoch=5), adaptation="donning")
    out = tmp_path_factory.mktemp("donning")
    model.save(out / "m.pt")
    return model, out / "m.pt", model.export(out, "m")


def test_the_adaptation_survives_save_load_and_onnx(exported):
    model, pt, paths = exported
    assert TrainedModel.load(pt).adaptation == {"kind": "donning", "seconds": ADAPT_S}
    runner = make_runner(paths["step"])
    assert isinstance(runner, DonningAdapter) and runner.adapting and runner.state == "adapting: 0 s of 60"


def test_the_live_runner_gives_the_offline_answers_once_the_first_minute_is_read(exported):
    model, _, paths = exported
    s = _donning(60, frames=3200)
    offline = model.predict(s.x, RATE)
    runner = make_runner(paths["step"])
    live = np.array([runner.step(f) for f in s.x])
    n = int(ADAPT_S * RATE)
    assert not runner.adapting and runner.state.startswith("adapted to this donning")
    past = n + model.config.receptive_field  # the history before it was standardised by part of the minute
    np.testing.assert_allclose(live[past:], offline[past:], atol=2e-3)


def test_a_fist_held_for_two_minutes_after_the_first_minute_does_not_move_the_adaptation(exported):
    _, _, paths = exported
    s = _donning(61, frames=int(ADAPT_S * RATE))
    runner = make_runner(paths["step"])
    for f in s.x:
        runner.step(f)
    mean, std = runner.mean.copy(), runner.std.copy()
    fist = s.x[np.argmax(s.y.sum(1))]  # the most flexed frame of the minute, held
    out = np.array([runner.step(fist) for _ in range(int(120 * RATE))])
    np.testing.assert_array_equal(runner.mean, mean)
    np.testing.assert_array_equal(runner.std, std)
    np.testing.assert_allclose(out[-1], out[200], atol=1e-3)  # the angles stay where the fist put them


def test_a_model_that_adapts_only_with_torch_is_refused_live(tmp_path):
    model = TrainedModel.new("tcn", [_donning(5)], adaptation="adabn")
    paths = model.export(tmp_path, "m")
    with pytest.raises(TeleFMGError, match="needs torch at run time"):
        make_runner(paths["step"])


def test_a_random_frame_split_holds_labels_out_of_training():
    s = _donning(6)
    y = s.y.copy()
    y[::3] = np.nan
    model = TrainedModel.fit("fcnn", [dataclasses.replace(s, y=y)], [], TrainConfig(epochs=1, max_steps_per_epoch=10))
    assert np.isfinite(model.norm.y_mean).all() and np.isfinite(model.meta["history"][0]["train_loss"])


class _Echo:
    """A stand-in runner that returns the frame it was given (what the adapter feeds the network)."""

    def __init__(self, rows: int, cols: int, rate: float) -> None:
        self.meta = {"grid_rows": rows, "grid_cols": cols, "adaptation": {"kind": "donning", "seconds": ADAPT_S}}
        self.meta["sample_rate_hz"] = rate
        self.warming_up = False

    def step(self, frame):
        return frame

    def reset(self):
        pass


@pytest.mark.parametrize("rows, cols, rate", [(4, 7, 40.0), (4, 16, 9.0)])
def test_the_live_adapter_reads_a_minute_at_any_rate_and_grid_and_a_dead_cell_stays_zero(rows, cols, rate):
    rng = np.random.default_rng(0)
    n = int(ADAPT_S * rate)
    frames = rng.normal(300, 40, (n + 50, rows * cols)) * rng.uniform(0.5, 2, rows * cols)
    frames[:, 3] = 0.0  # a dead cell
    adapter = DonningAdapter(_Echo(rows, cols, rate), rate)
    out = np.array([adapter.step(f) for f in frames])
    assert adapter.frames == n and not adapter.adapting
    z = out[n:]
    expected = (frames[n:] - frames[:n].mean(0)) / np.maximum(frames[:n].std(0), 1e-3)
    live = np.arange(rows * cols) != 3
    np.testing.assert_allclose(z[:, live], expected[:, live], rtol=1e-3, atol=1e-3)
    assert np.all(z[:, 3] == 0.0)
    adapter.reset()
    assert adapter.adapting and adapter.frames == 0


def test_fine_tuning_and_calibration_feed_a_donning_model_its_standardised_frames(monkeypatch):
    import model_export.finetune as ft
    from model_export.calibrate import calibrate_model

    s = _donning(7)
    model = TrainedModel.new("fcnn", [s], adaptation="donning")
    seen = {}

    def fake_train(net, cfg, tcfg, train, val, norm, progress=False, lr=None, film=None):
        seen["x"] = train[0].x
        return {}

    monkeypatch.setattr(ft, "train_model", fake_train)
    ft.finetune(model, [s], epochs=1)
    n = int(ADAPT_S * RATE)
    assert np.abs(seen["x"][:n].reshape(n, -1).mean(0)).max() < 1e-3  # standardised by the minute, not raw
    prompts = dataclasses.replace(s, x=s.x[:2400], y=s.y[:2400])
    assert calibrate_model(model, prompts, {"steps": 2}).adaptation == model.adaptation
    with pytest.raises(TeleFMGError, match="cannot be calibrated"):
        calibrate_model(TrainedModel.new("fcnn", [s], adaptation="adabn"), prompts)
