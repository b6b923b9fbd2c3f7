"""`telefmg ladder`: every row scored on the last 30 % of its donnings, the oracle on the same frames as
the new-donning row, the adapted model chosen on validation donnings, and bad --archs refused."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from model_export.config import TrainConfig
from model_export.data import Session
from model_export.ladder import FIGURES, run_ladder

RATE = 40.0


def donning(seed: int, frames: int = 3000, user_shift: float = 0.0) -> Session:
    """One donning: a fixed hand signal read through this donning's own per-cell gain and offset."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames) / RATE
    y = np.stack([30 + 25 * np.sin(2 * np.pi * (0.2 + 0.03 * j) * t + j) for j in range(10)], 1)
    mix = np.random.default_rng(99).normal(0, 1, (10, 28)) + user_shift
    x = (400 + (y - 30) @ mix * 4) * rng.uniform(0.5, 1.6, 28) + rng.normal(0, 150, 28)
    x += rng.normal(0, 3, x.shape)
    return Session(f"d{seed}", "u", x.reshape(frames, 4, 7).astype(np.float32), y.astype(np.float32), RATE)


def test_the_ladder_scores_every_row_the_oracle_and_the_adaptation_chosen_on_validation(tmp_path):
    train = [donning(k) for k in range(5)]
    val = [donning(k) for k in (20, 21)]
    test = [donning(k) for k in (30, 31, 32)]
    users = [donning(40, user_shift=0.3)]
    res = run_ladder(train, val, test, users, TrainConfig(seed=0), tmp_path, ("mean", "ridge", "ridge+donning"))
    rows = res["rows"]
    assert set(rows["random"]) == set(rows["temporal"]) == {"mean", "ridge"}  # adapted: rows c and d only
    assert set(rows["new_donning"]) == set(rows["new_user"]) == {"mean", "ridge", "ridge+donning"}
    assert rows["new_donning"]["ridge"]["donnings"] == 3 and rows["temporal"]["ridge"]["donnings"] == 5
    # each donning's own gain and offset: a new donning is harder than its own last 30 %, and the
    # first-minute standardisation wins most of it back
    assert rows["temporal"]["ridge"]["mean_deg"] < rows["new_donning"]["ridge"]["mean_deg"]
    assert rows["new_donning"]["ridge+donning"]["mean_deg"] < 0.8 * rows["new_donning"]["ridge"]["mean_deg"]
    assert res["best_plain"] == "ridge" and res["oracle_deg"] < rows["new_donning"]["ridge"]["mean_deg"]
    assert res["chosen_adapted"] == "ridge+donning" and all(k in res for k in FIGURES)
    saved = json.loads((tmp_path / "ladder.json").read_text())
    assert saved["donning_gap_closed_percent"] == res["donning_gap_closed_percent"]
    assert "| ridge + donning normalisation |" in (tmp_path / "ladder.md").read_text()


def test_archs_the_ladder_cannot_run_are_refused_with_the_choices():
    telefmg = str(Path(sys.executable).with_name("telefmg"))
    for archs, why in (("tcn+donning", "no plain model"), ("ridge,ridge+adabn", "cannot run ridge+adabn")):
        r = subprocess.run(
            [telefmg, "ladder", "--data", "none.h5", "--archs", archs, "--out", "x"], capture_output=True, text=True
        )
        assert r.returncode == 2 and why in r.stderr and "NAME+donning" in r.stderr and "Traceback" not in r.stderr


def test_every_model_the_ladder_runs_is_one_it_can_run():
    from model_export.ladder_kinds import LADDER_KINDS, runnable

    assert all(runnable(k) for k in LADDER_KINDS)
    assert not runnable("ridge+film") and not runnable("tcn+dann") and runnable("ridge+donning")
