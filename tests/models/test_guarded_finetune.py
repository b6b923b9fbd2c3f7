"""Fine-tuning that never leaves a new user worse: a minute is kept aside from every session's end,
the fine-tuning stops on it, and a result that does not lower its error is refused (the base model,
unchanged, is what the user gets)."""

import dataclasses

import numpy as np
import pytest
from models.donning_data import RATE
from models.donning_data import synthetic_donning as _donning

from model_export.finetune import finetune
from model_export.guarded_finetune import guarded_finetune, hold_out
from model_export.trained import TrainedModel
from telefmg.errors import TeleFMGError


def test_the_validation_minute_comes_from_every_sessions_end_in_proportion_and_trains_nothing():
    a, b = _donning(1, frames=6000), _donning(2, frames=3000)
    train, val = hold_out([a, b], 60.0, 100)
    assert sum(len(s) for s in val) == pytest.approx(60 * RATE, abs=2)
    assert [len(s) for s in val] == [1600, 800]
    for whole, part, kept in zip((a, b), train, val):
        np.testing.assert_array_equal(np.concatenate([part.x, kept.x]), whole.x)  # nothing lost, no overlap
        np.testing.assert_array_equal(kept.y, whole.y[len(part) :])


def test_too_little_data_to_keep_a_minute_aside_is_refused_with_the_length_to_record():
    with pytest.raises(TeleFMGError, match="too short to keep 60 s aside"):
        hold_out([_donning(1, frames=2500)], 60.0, 100)


def test_a_fine_tuning_that_makes_the_minute_worse_is_refused_and_the_base_model_kept():
    new_user = _donning(4, frames=4400)
    base = finetune(TrainedModel.new("fcnn", [new_user]), [new_user], epochs=2, lr=3e-3)  # already fits the user
    cut = len(new_user) - int(60 * RATE)
    y = new_user.y.copy()
    y[:cut] = y[:cut][::-1]  # what it would train on contradicts the signals; the kept minute does not
    res = guarded_finetune(base, [dataclasses.replace(new_user, y=y)], epochs=1, lr=3e-3)
    assert not res.kept and res.after > res.before
    for p, q in zip(base.net.state_dict().values(), res.model.net.state_dict().values()):
        assert np.array_equal(p.numpy(), q.numpy())


def test_a_fine_tuning_that_helps_is_kept_and_lowers_the_minute():
    base = TrainedModel.new("fcnn", [_donning(5)])
    res = guarded_finetune(base, [_donning(6, frames=4400)], epochs=1, lr=3e-3)
    assert res.kept and res.after < res.before
    assert res.summary()["validation_frames"] == 2400


@pytest.mark.emulator
@pytest.mark.slow
def test_telefmg_finetune_model_out_writes_a_usable_model_and_says_whether_it_kept_it(telefmg_cmd, tmp_path):
    import json
    import subprocess

    from hil_sim.dataset import generate_dataset
    from model_export.data import load_recordings

    base_data = generate_dataset(tmp_path / "base", "train", 1, 2.0, seed=21)
    base = TrainedModel.new("fcnn", load_recordings([base_data], label="angles"))
    base.save(tmp_path / "base.pt")
    user = generate_dataset(tmp_path / "user", "user2", 3, 1.2, seed=22)
    r = subprocess.run(
        telefmg_cmd
        + ["finetune", "--model", str(tmp_path / "base.pt"), "--base-training-frames", "4800", "--data", str(user)]
        + ["--fractions", "0.2", "--epochs", "1", "--lr", "1e-3", "--out", str(tmp_path / "ft")]
        + ["--model-out", str(tmp_path / "mine" / "user2")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    record = json.loads((tmp_path / "mine" / "user2.json").read_text())
    assert record["kind"] == "guarded fine-tuning" and record["validation_frames"] == 2400
    written = TrainedModel.load(tmp_path / "mine" / "user2.pt")
    assert written.calibration["kept"] == record["kept"]
    verdict = "kept" if record["kept"] else "refused"
    assert f"guarded fine-tuning {verdict}" in r.stderr and "use --model" in r.stderr
    if not record["kept"]:  # refused: the base model, unchanged
        assert record["test_deg"]["written"] == record["test_deg"]["base"]


def test_the_judge_decides_what_better_means():
    """Table III judges by the robot pose, not the angle error: a judge that finds every fine-tuning
    worse refuses even one that lowers the angle error."""
    base = TrainedModel.new("fcnn", [_donning(5)])
    calls = []

    def judge(model, sessions):
        calls.append(model is base)
        return 1.0 if model is base else 2.0

    res = guarded_finetune(base, [_donning(6, frames=4400)], epochs=1, lr=3e-3, judge=judge, min_gain=0.0)
    assert not res.kept and (res.before, res.after) == (1.0, 2.0) and calls == [True, False]
