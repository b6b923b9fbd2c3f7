"""Glove-free calibration and the paper's fine-tuning recipe: the prompted labels follow the prompts,
frozen batch norm keeps the base statistics, the paper's epoch counts the new data's windows, and
`telefmg calibrate` guides a person (the emulator's user follows the prompts) to a model that
`telefmg infer` runs, refusing a moving arm, a band that reads nothing and prompts not followed."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from model_export.calibrate import _settled, prompted_labels, prompts_end_s
from model_export.cli.calibration import BAND_ON_MIN_COUNTS, MAX_PROMPT_FIT_DEG, _check_band_on, checkpoint_for
from model_export.data import Session
from model_export.finetune import PAPER_BATCH, finetune
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from telefmg.errors import TeleFMGError
from telefmg.hand.poses import PROMPT_HOLD_S, PROMPT_MOVE_S, PROMPT_REST_S, PROMPTS, REST_POSE
from telefmg.inference import default_model_path as shipped_onnx

TELEFMG = str(Path(sys.executable).with_name("telefmg"))


def test_prompted_labels_hold_each_prompt_and_move_smoothly_between():
    assert np.allclose(prompted_labels(np.array([0.0, PROMPT_REST_S - 0.1])), REST_POSE)
    t = PROMPT_REST_S
    for angles in PROMPTS.values():
        mid = t + PROMPT_MOVE_S + PROMPT_HOLD_S / 2
        assert np.allclose(prompted_labels(np.array([mid]))[0], angles, atol=1e-4)
        t += PROMPT_MOVE_S + PROMPT_HOLD_S
    assert t == pytest.approx(prompts_end_s())
    path = prompted_labels(np.arange(0.0, t, 0.025))
    assert np.abs(np.diff(path, axis=0)).max() < 5.0  # deg per 25 ms frame: no jumps


def test_the_fit_stops_once_its_loss_has_settled_and_not_while_it_still_falls():
    falling = [1.0 / (1 + k) for k in range(100)]
    assert not _settled(falling, 25, 1e-4)
    flat = [1.0] * 10 + [0.5] * 26
    assert _settled(flat, 25, 1e-4) and not _settled(flat[:-1], 25, 1e-4)
    assert not _settled([1.0] * 300, 0, 1e-4)  # patience 0: every step runs


def _sessions(n=3, frames=400, seed=0):
    rng = np.random.default_rng(seed)
    return [
        Session(
            f"s{k}",
            "u",
            rng.normal(0, 50, (frames, 4, 7)).astype(np.float32),
            rng.normal(30, 10, (frames, 10)).astype(np.float32),
        )
        for k in range(n)
    ]


def _bn_means(model):
    return [m.running_mean.clone() for m in model.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]


def test_frozen_batch_norm_keeps_the_base_statistics_and_the_weights_still_move():
    data = _sessions()
    model = TrainedModel.new("tcn", data, seed=0)
    base_bn = _bn_means(model.net)
    frozen = finetune(model, data, epochs=1, lr=1e-3, paper_epochs=True, freeze_batchnorm=True)
    drifted = finetune(model, data, epochs=1, lr=1e-3, paper_epochs=True, freeze_batchnorm=False)
    assert all(torch.equal(a, b) for a, b in zip(base_bn, _bn_means(frozen.net)))
    assert not all(torch.equal(a, b) for a, b in zip(base_bn, _bn_means(drifted.net)))
    w0, w1 = model.net.state_dict(), frozen.net.state_dict()
    assert any(not torch.equal(w0[k], w1[k]) for k in w0 if "running" not in k and "num_batches" not in k)


def test_the_paper_epoch_is_every_window_of_the_new_data_once(monkeypatch):
    import model_export.finetune as ft

    seen = {}

    def fake_train(model, cfg, tcfg, train, val, norm, progress=False, lr=None, film=None):
        from model_export.train import steps_per_epoch

        seen["steps"] = steps_per_epoch(cfg, tcfg, sum(len(s) for s in train))
        return {}

    monkeypatch.setattr(ft, "train_model", fake_train)
    data = _sessions(1, 3200)
    ft.finetune(TrainedModel.new("tcn", data), data, paper_epochs=True)
    assert seen["steps"] == 3200 // PAPER_BATCH
    ft.finetune(TrainedModel.new("tcn", data), data, paper_epochs=False)
    assert seen["steps"] <= 2  # the trainer's own epoch: a couple of big batches


def test_a_spread_share_holds_every_part_of_the_recording_and_in_order_the_first_frames():
    from model_export.finetune import take_fraction

    def session(name, start, n):  # frame k's value is its index in the whole recording
        x = np.arange(start, start + n, dtype=np.float32)[:, None, None] * np.ones((1, 4, 7), np.float32)
        return Session(name, "u", x, np.zeros((n, 10), np.float32))

    sessions = [session("a", 0, 3000), session("b", 3000, 1000)]
    first = take_fraction(sessions, 400)
    assert [len(s) for s in first] == [400] and first[0].x[-1, 0, 0] == 399
    spread = take_fraction(sessions, 400, pieces=8)
    assert sum(len(s) for s in spread) == 400 and all(len(s) == 50 for s in spread)
    starts = [int(s.x[0, 0, 0]) for s in spread]
    assert starts == sorted(starts) and starts[0] == 0 and starts[-1] == 4000 - 50  # each end reached
    assert sum(s.name.startswith("a/") for s in spread) == 6  # runs in proportion to each session's length
    for s in spread:  # each run is contiguous and inside one session
        v = s.x[:, 0, 0]
        assert np.all(np.diff(v) == 1) and (v[-1] < 3000 or v[0] >= 3000)


def test_fine_tuning_on_runs_shorter_than_the_receptive_field_is_refused_not_a_silent_no_op():
    rf = 64  # the TCN's receptive field
    short = Session("s", "u", np.ones((rf, 4, 7), np.float32), np.zeros((rf, 10), np.float32))
    model = TrainedModel.new("tcn", [short], seed=0)
    assert model.config.receptive_field == rf
    with pytest.raises(TeleFMGError, match="receptive field"):
        finetune(model, [short], epochs=1)


def test_band_on_check_refuses_a_band_that_reads_nothing():
    t = np.arange(0.0, prompts_end_s(), 0.025)
    flat = np.random.default_rng(0).normal(0, 2, (len(t), 28))
    with pytest.raises(TeleFMGError, match="barely changed between rest and fist"):
        _check_band_on(flat, t)
    pressed = flat.copy()
    pressed[(t > PROMPT_REST_S + PROMPT_MOVE_S + PROMPT_HOLD_S), 5] += 4 * BAND_ON_MIN_COUNTS
    _check_band_on(pressed, t)


def test_checkpoint_for_finds_the_checkpoint_or_says_what_to_give(tmp_path):
    assert checkpoint_for(None) == shipped_checkpoint()
    assert checkpoint_for(str(Path("x") / "tcn_demo.step.onnx")) == shipped_checkpoint()
    with pytest.raises(TeleFMGError, match=r"give the checkpoint \(.pt\)"):
        checkpoint_for(str(tmp_path / "mine.step.onnx"))


def _run(*args, timeout=280):
    return subprocess.run([TELEFMG, *args], capture_output=True, text=True, timeout=timeout)


@pytest.mark.emulator
def test_calibrate_refuses_an_arm_that_moves_during_the_rest(tmp_path):
    r = _run("calibrate", "--port", "sim://?scenario=single&minutes=0.05&seed=2", "--out", str(tmp_path / "m"))
    assert r.returncode != 0 and "the arm moved during the rest prompt" in r.stderr
    assert "Traceback" not in r.stderr and not list(tmp_path.iterdir())


@pytest.mark.emulator
@pytest.mark.slow
def test_calibrate_guides_the_user_to_a_model_that_infer_runs(tmp_path):
    out = tmp_path / "pop101"
    r = _run("calibrate", "--port", "sim://?scenario=prompts&user=pop101&seed=5", "--out", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    assert "[1/10] OPEN HAND" in r.stderr and "REST" in r.stderr
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    fit = summary["calibration"]["prompt_fit_deg"]
    assert fit["after"] < fit["before"] and fit["after"] < MAX_PROMPT_FIT_DEG
    import onnx

    meta = {p.key: p.value for p in onnx.load(summary["step"]).metadata_props}
    assert json.loads(meta["calibration"])["kind"] == "glove-free prompts"
    base = json.loads({p.key: p.value for p in onnx.load(str(shipped_onnx())).metadata_props}["normalization"])
    adapted = json.loads(meta["normalization"])
    assert not np.allclose(adapted["x_std"], base["x_std"])  # the per-sensor gains folded into the input norm
    assert np.allclose(adapted["y_mean"], base["y_mean"])
    r = _run(
        "infer", "--port", "sim://?user=pop101&seed=5", "--model", summary["step"], "--count", "80", "--format", "jsonl"
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert len(r.stdout.splitlines()) == 80


@pytest.mark.emulator
@pytest.mark.slow
def test_new_users_runs_every_method_on_a_small_plan_and_reports_the_three_figures(tmp_path):
    from research.new_users import FIGURES, Plan, run_new_users

    plan = Plan(
        train_users=2,
        train_sessions=1,
        session_min=0.6,
        unseen=1,
        unseen_min=3.0,
        test_min=0.5,
        fractions=(0.05,),
        curve_users=0,
        epochs=1,
        max_steps=5,
        jobs=2,
    )
    res = run_new_users(tmp_path, plan, log=print)
    row = res["per_user"]["pop100"]
    assert set(row) == {
        "single_user",
        "zero_shot",
        "calibrated",
        "zero_shot_soon",
        "calibrated_soon",
        "finetune_0.05",
        "finetune_0.05_in_order",
    }
    assert all(0 < v < 90 for v in row.values())
    assert set(FIGURES) <= set(res) and len(FIGURES) == 5
    for k in FIGURES:
        assert np.isfinite(res[k])
    assert json.loads((tmp_path / "new_users.json").read_text())["plan"]["train_users"] == 2


@pytest.mark.emulator
def test_calibrate_from_a_recording_of_the_prompts_writes_a_model_and_refuses_a_wrong_rate(tmp_path):
    from hil_sim.dataset import generate_dataset

    # the emulator's `prompts` scenario is the timeline from its rest on, as `telefmg view` records it
    rec = generate_dataset(tmp_path / "rec", "pop101", 1, 1.1, scenario="prompts", seed=5)
    r = _run("calibrate", "--from", str(rec), "--out", str(tmp_path / "m"))
    assert r.returncode == 0, r.stderr[-2000:]
    summary = json.loads(r.stdout.strip().splitlines()[-1])
    fit = summary["calibration"]["prompt_fit_deg"]
    assert fit["after"] < fit["before"] and Path(summary["step"]).exists()
    fast = generate_dataset(tmp_path / "rec100", "pop101", 1, 1.1, rate_hz=100, scenario="prompts", seed=5)
    r = _run("calibrate", "--from", str(fast), "--out", str(tmp_path / "m100"))
    assert r.returncode != 0 and "recorded at 100 Hz, the model runs at 40 Hz" in r.stderr, r.stderr
    assert not list(tmp_path.glob("m100*"))
