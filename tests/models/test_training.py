"""Training on a small emulator dataset: learns, is deterministic, and checkpoints load safely."""

import numpy as np
import pytest
import torch

from hil_sim.dataset import generate_dataset
from model_export.config import TrainConfig
from model_export.data import Normalizer, load_recordings, split_sessions
from model_export.evaluate import stats_tests, table1
from model_export.registry import build_model, default_config
from model_export.trained import TrainedModel
from telefmg.errors import TeleFMGError

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    path = generate_dataset(tmp_path_factory.mktemp("ds"), "train", 3, 1.5, seed=11)
    return load_recordings([path], label="true_angles")


def _train(kind, train, test, norm, epochs=3):
    cfg = default_config(kind)
    if kind == "transformer":  # the paper's five blocks train for minutes on CPU; one checks the code path
        cfg.tf_blocks = 1
    model = TrainedModel(build_model(cfg, seed=0), cfg, norm)
    model.train(TrainConfig(epochs=epochs, max_steps_per_epoch=40, patience=10), train, test)
    return model


@pytest.mark.parametrize("kind", ["tcn", "fcnn", "cnn", "lstm", "fcnn5", "transformer"])
def test_every_model_beats_predicting_the_mean(sessions, kind):
    train, test = split_sessions(sessions, 1)
    norm = Normalizer.fit(train)
    model = _train(kind, train, test, norm, epochs={"transformer": 2, "lstm": 12}.get(kind, 4))
    err = model.errors(test).mean()
    mean_err = np.abs(test[0].y - norm.y_mean).mean()
    assert err < 0.8 * mean_err


def test_training_is_deterministic(sessions):
    train, test = split_sessions(sessions, 1)
    norm = Normalizer.fit(train)
    a = _train("tcn", train, [], norm, epochs=1)
    b = _train("tcn", train, [], norm, epochs=1)
    for pa, pb in zip(a.net.state_dict().values(), b.net.state_dict().values()):
        assert torch.equal(pa, pb)


def test_a_trained_model_round_trips_with_its_normalisation_calibration_and_provenance(sessions, tmp_path):
    train, test = split_sessions(sessions, 1)
    model = TrainedModel.new("cnn", train, seed=0)
    model.meta["rate_hz"] = 40.0
    model.calibration = {"kind": "glove-free prompts", "frames": 123}
    model.save(tmp_path / "m.pt")
    back = TrainedModel.load(tmp_path / "m.pt")
    assert back.config == model.config and back.meta["rate_hz"] == 40.0 and back.calibration == model.calibration
    np.testing.assert_allclose(back.norm.x_mean, model.norm.x_mean)
    np.testing.assert_allclose(back.predict(test[0].x), model.predict(test[0].x), atol=1e-5)
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(TeleFMGError, match="not a TeleFMG model"):
        TrainedModel.load(tmp_path / "bad.pt")
    with pytest.raises(TeleFMGError, match="no such model"):
        TrainedModel.load(tmp_path / "missing.pt")


def test_fit_records_where_the_model_came_from(sessions):
    train, test = split_sessions(sessions, 1)
    tcfg = TrainConfig(epochs=1, max_steps_per_epoch=3, seed=0)
    model = TrainedModel.fit("fcnn", train, [], tcfg)
    assert model.meta["train_frames"] == sum(len(s) for s in train)
    assert model.meta["sessions"] == [s.name for s in train] and len(model.meta["history"]) == 1
    assert model.errors(test).shape[1] == 10


def test_tables_and_tests_are_computed():
    rng = np.random.default_rng(0)
    errors = {"A": np.abs(rng.normal(5, 1, (500, 10))), "B": np.abs(rng.normal(8, 1, (500, 10)))}
    t1 = table1(errors)
    assert t1["A"]["mean_deg"] < t1["B"]["mean_deg"]
    tests = stats_tests(errors)
    assert tests["anova"]["p"] < 1e-6 and tests["tukey"][0]["p"] < 1e-6
