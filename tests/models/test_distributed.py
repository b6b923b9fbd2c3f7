"""`telefmg train --nproc N`: DistributedDataParallel over local worker processes (gloo on CPU)."""

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from model_export.config import TrainConfig
from model_export.data import Normalizer, load_recordings
from model_export.distributed import train_parallel
from model_export.registry import build_model, default_config
from model_export.train import predict, train_model
from model_export.trained import TrainedModel
from telefmg.errors import TeleFMGError

CLI = [str(Path(sys.executable).with_name("telefmg"))]


@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    out = tmp_path_factory.mktemp("ddp")
    subprocess.run(
        CLI + ["sim-dataset", "--out", str(out), "--sessions", "7", "--minutes", "1", "--seed", "5", "--jobs", "2"],
        check=True,
        capture_output=True,
        timeout=300,
    )
    return out / "train.h5", load_recordings([out / "train.h5"])


def test_two_workers_follow_the_single_process_validation_curve(sessions):
    _, s = sessions
    train, val = s[:6], s[6:]
    norm = Normalizer.fit(train)
    cfg = default_config("fcnn")
    tcfg = TrainConfig(epochs=4, max_steps_per_epoch=60, seed=1, patience=10)
    one = build_model(cfg, 1)
    two, one_start = copy.deepcopy(one), copy.deepcopy(one)
    start = {k: v.clone() for k, v in two.state_dict().items()}
    r1 = train_model(one, cfg, tcfg, train, val, norm, progress=False)
    r2 = train_parallel(2, two, cfg, tcfg, train, val, norm, progress=False)
    assert len(r2["history"]) == len(r1["history"]) == 4
    assert any(not torch.equal(start[k], v) for k, v in two.state_dict().items())  # rank 0's weights came back
    c1 = [h["val_loss"] for h in r1["history"]]
    c2 = [h["val_loss"] for h in r2["history"]]
    untrained = float(np.mean([np.mean((predict(one_start, cfg, norm.x(v.x)) - norm.y(v.y)) ** 2) for v in val]))
    assert min(c2) < 0.8 * untrained, (untrained, c2)  # it learnt
    assert abs(min(c2) - min(c1)) / min(c1) < 0.2, (c1, c2)  # the same curve within the run-to-run noise


def test_the_command_trains_with_two_workers_and_refuses_more_workers_than_sessions(sessions, tmp_path):
    path, s = sessions
    ckpt = tmp_path / "m.pt"
    r = subprocess.run(
        CLI
        + ["train", "--data", str(path), "--arch", "fcnn", "--epochs", "2", "--max-steps", "10"]
        + ["--nproc", "2", "--no-progress", "--out", str(ckpt)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr
    assert len(TrainedModel.load(ckpt).meta["history"]) == 2
    with pytest.raises(TeleFMGError, match="--nproc 3 needs at least 3 training sessions"):
        cfg = default_config("fcnn")
        train_parallel(3, build_model(cfg, 0), cfg, TrainConfig(), s[:2], [], Normalizer.fit(s[:2]), progress=False)
