"""Glove calibration from reference poses, and the guided collection, against the emulator."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from telefmg.hand.glove import REFERENCE_POSES, GloveCalibration
from telefmg.recording.reader import list_sessions, open_recording

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)

CLI = [str(Path(sys.executable).with_name("telefmg"))]  # the console script: no source tree on sys.path


def test_glove_calibrate_from_the_virtual_users_poses(tmp_path):
    out = tmp_path / "glove.json"
    r = subprocess.run(
        CLI + ["glove-calibrate", "--port", "sim://?device=glove&scenario=calibration&seed=1", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=90,
    )
    assert r.returncode == 0, r.stderr
    cal = GloveCalibration.load(out)
    assert cal.counts.shape == (3, 10)
    # the calibration maps each pose's own readings back to that pose
    for k, angles in enumerate(REFERENCE_POSES.values()):
        np.testing.assert_allclose(cal.apply(cal.counts[k]), angles, atol=1e-3)
    # flex sensors fall as they bend, potentiometers rise: both monotone and well separated
    assert (cal.counts[2, :5] < cal.counts[0, :5] - 200).all()
    assert (cal.counts[2, 5:] > cal.counts[0, 5:] + 200).all()


def test_bad_calibration_file_is_refused(tmp_path):
    p = tmp_path / "x.json"
    p.write_text(json.dumps({"format": "something-else"}))
    r = subprocess.run(
        CLI
        + [
            "record",
            "--port",
            "sim://",
            "--out",
            str(tmp_path / "o.h5"),
            "--duration",
            "1",
            "--glove-calibration",
            str(p),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and "glove calibration" in r.stderr


def test_collect_prompts_through_the_protocol_and_records(tmp_path):
    out = tmp_path / "c.h5"
    r = subprocess.run(
        CLI
        + [
            "collect",
            "--port",
            "sim://?seed=8",
            "--glove",
            "sim://?seed=8&device=glove",
            "--out",
            str(out),
            "--phase-s",
            "0.6",
            "--baseline-frames",
            "30",
            "--max-spread",
            "300",
        ],
        capture_output=True,
        text=True,
        timeout=90,
    )
    assert r.returncode == 0, r.stderr
    for phrase in ("Relax your arm", "one finger at a time", "two fingers", "All fingers", "Gestures", "Grasps"):
        assert phrase in r.stderr
    f = open_recording(out)
    g = f[list_sessions(f)[0]]
    assert len(g["band/seq"]) > 100 and len(g["labels/angles"]) == len(g["band/seq"])
    f.close()
