"""A glove-free calibration fades as the band drifts (docs/RESULTS.md): infer and teleop say so when
the model's calibration is older than about a quarter of an hour, and say nothing otherwise."""

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from telefmg.inference import CALIBRATION_FRESH_MIN, default_model_path, stale_calibration_note

CLI = [str(Path(sys.executable).with_name("telefmg"))]


def _meta(minutes_ago: float, now: float) -> dict:
    return {"calibration": {"date": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(now - 60 * minutes_ago))}}


def test_an_old_calibration_gets_a_note_naming_its_age_and_the_fix():
    now = time.time()
    note = stale_calibration_note(_meta(40, now), now)
    assert note is not None and "40 min ago" in note and "telefmg calibrate" in note


def test_a_fresh_calibration_an_uncalibrated_model_and_an_unreadable_date_get_none():
    now = time.time()
    assert stale_calibration_note(_meta(CALIBRATION_FRESH_MIN - 2, now), now) is None
    assert stale_calibration_note({}, now) is None
    assert stale_calibration_note({"calibration": {"date": "yesterday"}}, now) is None
    assert stale_calibration_note({"calibration": "glove-free"}, now) is None


@pytest.mark.emulator
def test_infer_prints_the_note_for_a_model_calibrated_long_ago(tmp_path):
    onnx = pytest.importorskip("onnx")
    m = onnx.load(str(default_model_path()))
    prop = m.metadata_props.add()
    prop.key, prop.value = "calibration", json.dumps(_meta(90, time.time())["calibration"])
    path = tmp_path / "old.step.onnx"
    onnx.save(m, str(path))
    r = subprocess.run(
        [*CLI, "infer", "--port", "sim://", "--model", str(path), "--format", "jsonl", "--count", "5"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "calibrated 90 min ago" in r.stderr and len(r.stdout.splitlines()) == 5
