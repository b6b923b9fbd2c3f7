"""Donning conditioning (FiLM) and feature alignment (CORAL): the summary reads what a donning changes,
a fresh conditioned model is the per-donning standardisation, a trained one keeps its conditioner through
save, load and ONNX, the host (numpy, no torch) gives the offline answers and holds them through a long
fist; the alignment loss sees the donnings apart and a model trained with it runs as a plain one."""

import numpy as np
import pytest
import torch
from models.donning_data import RATE
from models.donning_data import synthetic_donning as donning

from model_export.alignment import FeatureAlignment, coral
from model_export.augment import PHYSICS
from model_export.config import TrainConfig
from model_export.data import Normalizer
from model_export.donning import ADAPT_S
from model_export.train import Prepared
from model_export.trained import TrainedModel
from telefmg.inference import make_runner
from telefmg.inference.film import FilmAdapter, donning_summary, film_affine, first_minute_moments, summary_size


@pytest.mark.parametrize("rows, cols", [(4, 7), (8, 8)])
def test_the_summary_reads_levels_spreads_and_neighbours_and_a_dead_cell_stays_finite(rows, cols):
    rng = np.random.default_rng(0)
    shared = rng.normal(0, 1, (600, 1))
    u = shared + 0.3 * rng.normal(0, 1, (600, rows * cols))  # every cell moves with its neighbours
    u[:, 3] = 0.0  # a dead cell
    s = donning_summary(u, rows, cols)
    cells = rows * cols
    assert s.shape == (summary_size(rows, cols),) and np.isfinite(s).all()
    np.testing.assert_allclose(s[:cells], u.mean(0), atol=1e-12)
    quant = s[2 * cells : 5 * cells].reshape(3, cells)
    z = (u - u.mean(0)) / first_minute_moments(u)[1]
    np.testing.assert_allclose(quant, np.quantile(z, (0.1, 0.5, 0.9), axis=0), atol=1e-12)
    corr = s[5 * cells :]
    assert np.median(corr) > 0.8  # live cells: correlated neighbours
    assert corr[3] == 0.0  # the dead cell (row 0, col 3) with its right neighbour: no correlation
    doubled = donning_summary(2 * u + 5, rows, cols)  # the band pressed twice as hard, offset
    np.testing.assert_allclose(doubled[cells : 2 * cells] - s[cells : 2 * cells], np.log(2), atol=0.25)
    np.testing.assert_allclose(doubled[2 * cells :], s[2 * cells :], atol=0.3)  # shape and coupling stay


def test_a_fresh_conditioned_model_reads_each_donning_standardised_by_its_first_minute():
    train = [donning(k) for k in range(3)]
    model = TrainedModel.new("fcnn", train, adaptation="film")
    s = donning(40, frames=3000)
    u = model.norm.x(s.x).reshape(len(s), -1)
    mean, std = first_minute_moments(u[: int(ADAPT_S * RATE)])
    expected = ((u - mean) / std).reshape(s.x.shape)
    np.testing.assert_allclose(model.film().donning(s.x, RATE), expected, atol=1e-5)


@pytest.fixture(scope="module")
def conditioned(tmp_path_factory):
    train, val = [donning(k) for k in range(4)], [donning(9)]
    tcfg = TrainConfig(epochs=2, max_steps_per_epoch=15, augment=PHYSICS.as_dict())
    model = TrainedModel.fit("tcn", train, val, tcfg, adaptation="film")
    out = tmp_path_factory.mktemp("film")
    model.save(out / "m.pt")
    return model, out / "m.pt", model.export(out, "m")


def test_the_conditioner_trains_and_survives_save_load_and_onnx(conditioned):
    model, pt, paths = conditioned
    assert float(model.conditioner.out.weight.detach().abs().max()) > 0  # it moved from the plain standardisation
    loaded = TrainedModel.load(pt)
    assert loaded.adaptation == {"kind": "film", "seconds": ADAPT_S}
    s = donning(50, frames=3000)
    np.testing.assert_array_equal(loaded.predict(s.x, RATE), model.predict(s.x, RATE))
    runner = make_runner(paths["step"])
    assert isinstance(runner, FilmAdapter) and runner.state == "adapting: 0 s of 60"


def test_the_host_conditioner_is_the_trained_one():
    cond = TrainedModel.new("fcnn", [donning(k) for k in range(3)], adaptation="film").conditioner
    with torch.no_grad():
        for p in cond.parameters():
            p.normal_(0, 0.3, generator=torch.Generator().manual_seed(1))
        summary = torch.as_tensor(np.random.default_rng(2).normal(0, 1, (5, summary_size(4, 7))), dtype=torch.float32)
        gain, offset = cond(summary)
    host_gain, host_offset = film_affine(cond.as_metadata(), summary.numpy().astype(np.float64))
    np.testing.assert_allclose(host_gain, gain.numpy(), rtol=1e-5)
    np.testing.assert_allclose(host_offset, offset.numpy(), atol=1e-5)


def test_live_gives_the_offline_answers_after_the_minute_and_a_held_fist_moves_nothing(conditioned):
    model, _, paths = conditioned
    s = donning(60, frames=3200)
    runner = make_runner(paths["step"])
    live = np.array([runner.step(f) for f in s.x])
    past = int(ADAPT_S * RATE) + model.config.receptive_field
    assert runner.state.startswith("adapted to this donning")
    np.testing.assert_allclose(live[past:], model.predict(s.x, RATE)[past:], atol=2e-3)
    gain, offset, mean = runner.gain.copy(), runner.offset.copy(), runner.mean.copy()
    fist = s.x[np.argmax(s.y.sum(1))]
    out = np.array([runner.step(fist) for _ in range(int(120 * RATE))])
    for before, after in ((gain, runner.gain), (offset, runner.offset), (mean, runner.mean)):
        np.testing.assert_array_equal(after, before)
    np.testing.assert_allclose(out[-1], out[200], atol=1e-3)


def test_the_alignment_loss_is_zero_for_alike_donnings_and_grows_with_their_difference():
    rng = torch.Generator().manual_seed(0)
    f = torch.randn(400, 16, generator=rng)
    groups = torch.arange(400) % 4
    alike = float(coral(f, groups))
    shifted = f + (groups[:, None] == 1) * 2.0
    scaled = f * torch.where(groups[:, None] == 2, 3.0, 1.0)
    assert alike < 0.1 * float(coral(shifted, groups)) and alike < 0.1 * float(coral(scaled, groups))
    assert float(coral(f, torch.zeros(400, dtype=torch.long))) == 0.0  # one donning: nothing to align


def test_an_aligned_batch_holds_a_few_donnings_in_equal_shares_and_the_loss_reaches_the_first_layer():
    sessions = [donning(k, frames=800) for k in range(6)]
    data = Prepared(sessions, Normalizer.fit(sessions), torch.device("cpu"))
    xb, _ = data.windows(np.random.default_rng(0), 64, 1, groups=4)
    counts = np.bincount(data.last_index)
    assert sorted(counts[counts > 0]) == [16, 16, 16, 16]
    model = TrainedModel.new("fcnn", sessions).net
    align = FeatureAlignment(model)
    model(xb)
    align.loss(data.last_index).backward()
    first = next(m for m in model.modules() if isinstance(m, torch.nn.Linear))
    assert first.weight.grad is not None and float(first.weight.grad.abs().sum()) > 0


def test_a_model_trained_with_aligned_features_runs_as_a_plain_model(tmp_path):
    from model_export.device_blob import blob_from_model

    model = TrainedModel.fit(
        "tcn", [donning(k) for k in range(3)], [], TrainConfig(epochs=1, max_steps_per_epoch=3), adaptation="coral"
    )
    runner = make_runner(model.export(tmp_path, "m")["step"])
    assert type(runner).__name__ == "StepRunner"
    assert len(blob_from_model(model, "float32")) > 0  # the band can run it too


@pytest.mark.parametrize("adaptation", ["film", "coral"])
def test_both_train_and_predict_on_9_hz_donnings_of_unequal_length_one_shorter_than_a_minute(adaptation):
    import dataclasses

    # FlexGrid's sessions: ~9 Hz, a few hundred frames each, one under a minute (its whole length is its minute)
    train = [dataclasses.replace(donning(k, frames=n, dead=5 if k == 1 else None), rate_hz=9.0) for k, n in
             enumerate((300, 700, 1000, 560))]  # fmt: skip
    model = TrainedModel.fit("fcnn", train, [], TrainConfig(epochs=1, max_steps_per_epoch=4, augment=PHYSICS.as_dict()),
                             adaptation=adaptation)  # fmt: skip
    test = dataclasses.replace(donning(50, frames=400), rate_hz=9.0)
    pred = model.predict(test.x, test.rate_hz)
    assert pred.shape == (400, 10) and np.isfinite(pred).all()
