"""The shipped donning-adapted TCN (tcn_film, `make model`: the plain demo TCN's data and training,
conditioned on each donning's own first minute): `telefmg infer` on an unseen virtual user shows its
adaptation state, and after the first minute its live angles are closer to the glove's than the plain
shipped TCN's."""

import subprocess
import sys

import numpy as np
import pytest

from hil_sim.dataset import generate_dataset
from model_export.data import load_recordings
from telefmg.errors import TeleFMGError
from telefmg.inference import make_runner, model_file, shipped_models


def test_both_demo_models_ship_by_name_and_a_wrong_name_lists_them():
    assert {"tcn_demo", "tcn_film"} <= set(shipped_models())
    assert model_file("tcn_film").name == "tcn_film.step.onnx"
    with pytest.raises(TeleFMGError, match="no such model tcn_flim; .*tcn_demo, tcn_film"):
        model_file("tcn_flim")


@pytest.mark.slow
def test_infer_on_an_unseen_user_shows_the_adaptation_and_reads_it_better_after_the_first_minute(tmp_path):
    frames = 62 * 40  # past the first minute at the model's 40 Hz
    cmd = ["infer", "--port", "sim://?user=pop105&realtime=0", "--model", "tcn_film", "--count", str(frames)]
    r = subprocess.run([sys.executable, "-m", "telefmg.cli", *cmd, "--format", "jsonl"], capture_output=True,
                       text=True, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "adapting: 0 s of 60" in r.stderr and "adapting: 50 s of 60" in r.stderr
    assert "adapted to this donning (60 s read)" in r.stderr
    assert len(r.stdout.splitlines()) == frames
    # the error, on a recording of the same user with the glove: the runner infer uses, frame by frame
    (s,) = load_recordings([generate_dataset(tmp_path, "pop105", sessions=1, minutes=3, seed=7)])
    after = int(60 * s.rate_hz)
    errors = {}
    for name in ("tcn_demo", "tcn_film"):
        runner = make_runner(name, s.rate_hz)
        errors[name] = float(np.abs(np.array([runner.step(f) for f in s.x]) - s.y)[after:].mean())
    print(errors)
    assert errors["tcn_film"] < 0.93 * errors["tcn_demo"], errors


def test_teleop_says_the_adaptation_state_as_infer_does():
    cmd = ["teleop", "--port", "sim://?user=pop105&realtime=0", "--model", "tcn_film", "--hand", "allegro"]
    cmd += ["--sink", "udp://127.0.0.1:9", "--duration", "4"]
    r = subprocess.run([sys.executable, "-m", "telefmg.cli", *cmd], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "adapting: 0 s of 60" in r.stderr and "adapting: 10 s of 60" in r.stderr  # 400 frames in 4 s
