"""Recording: schema, refusal to overwrite, survival of kill -9, inspect on bad files."""

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from telefmg.errors import TeleFMGError
from telefmg.recording.reader import list_sessions, load_session, open_recording

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)

CLI = [str(Path(sys.executable).with_name("telefmg"))]  # the console script: no source tree on sys.path


def test_record_band_and_glove_then_inspect(tmp_path):
    out = tmp_path / "s.h5"
    r = subprocess.run(
        CLI
        + [
            "record",
            "--port",
            "sim://?seed=3",
            "--glove",
            "sim://?seed=3&device=glove",
            "--out",
            str(out),
            "--duration",
            "3",
            "--baseline-frames",
            "40",
            "--max-spread",
            "200",
            "--user",
            "alice",
            "--anthropometrics",
            "28,17.5,24",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    f = open_recording(out)
    s = load_session(f, list_sessions(f)[0])
    assert s["user"] == {
        "name": "alice",
        "forearm_length_cm": 28.0,
        "lower_circumference_cm": 17.5,
        "upper_circumference_cm": 24.0,
    }
    assert s["raw"].shape[1] == 28 and len(s["raw"]) >= 100 and s["angles"].shape == (len(s["raw"]), 10)
    assert np.isfinite(s["angles"]).all()
    g = f[list_sessions(f)[0]]
    assert g["baselines/id"][()].tolist() == [1]
    assert json.loads(g.attrs["band_info"])["n"] == 28
    f.close()
    r2 = subprocess.run(
        CLI + ["record", "--port", "sim://", "--out", str(out), "--duration", "1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r2.returncode == 2 and "--append" in r2.stderr
    r3 = subprocess.run(CLI + ["inspect", str(out), "--json"], capture_output=True, text=True, timeout=60)
    info = json.loads(r3.stdout)
    assert info["sessions"][0]["missing_frames"] == 0 and info["sessions"][0]["labelled_frames"] > 100


def _frames_on_disk(path) -> int:
    try:
        with h5py.File(path, "r", swmr=True) as f:
            return len(f["session_000/band/seq"])
    except (OSError, KeyError):
        return 0  # not created, or its datasets not there yet


def test_recording_survives_kill_9(tmp_path):
    out = tmp_path / "killed.h5"
    p = subprocess.Popen(
        CLI
        + [
            "record",
            "--port",
            "sim://?seed=4",
            "--out",
            str(out),
            "--duration",
            "60",
            "--baseline-frames",
            "0",
            "--rate",
            "100",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 30
    while _frames_on_disk(out) < 200:  # poll the file the recorder flushes, as a reader following it would
        assert time.monotonic() < deadline and p.poll() is None, "the recorder wrote nothing"
        time.sleep(0.1)
    p.send_signal(signal.SIGKILL)
    p.wait()
    f = open_recording(out)
    seq = f["session_000/band/seq"][()]
    raw = f["session_000/band/raw"][()]
    f.close()
    assert len(seq) >= 200  # what a follower saw flushed before the kill is all still there
    assert len(raw) == len(seq)
    assert (np.diff(seq) == 1).all()  # every frame up to the last flush, none missing


def test_inspect_refuses_non_hdf5_and_foreign_hdf5(tmp_path):
    txt = tmp_path / "notes.txt"
    txt.write_text("hello")
    with pytest.raises(TeleFMGError, match="not an HDF5 file"):
        open_recording(txt)
    foreign = tmp_path / "other.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = np.arange(3)
    with pytest.raises(TeleFMGError, match="not a TeleFMG recording"):
        open_recording(foreign)
    r = subprocess.run(CLI + ["inspect", str(foreign)], capture_output=True, text=True, timeout=30)
    assert r.returncode == 2 and r.stderr.startswith("telefmg: error E61")


def test_a_damaged_chunk_is_refused_not_read_as_numbers(tmp_path):
    from telefmg.driver.frames import Frames
    from telefmg.recording.writer import RecordingWriter

    path = tmp_path / "d.h5"
    n = 300
    ar = np.arange(n)
    frames = Frames(
        ar,
        ar * 25_000,
        ar * 0.025,
        ar * 0.025,
        np.zeros(n, np.uint8),
        np.ones(n, np.uint16),
        np.full((n, 28), 1000, np.uint16),
        np.zeros((n, 28), np.float32),
    )
    with RecordingWriter(path, band_info={"n": 28}, rate_hz=40) as w:
        w.write_frames("band", frames)
    with h5py.File(path, "r") as f:
        assert isinstance(f.attrs["format"], np.bytes_)  # text inline in the checksummed header
        offset = f["session_000/band/raw"].id.get_chunk_info(0).byte_offset
    data = bytearray(path.read_bytes())
    data[offset + 10] ^= 0x01
    path.write_bytes(bytes(data))
    f = open_recording(path)
    with pytest.raises(TeleFMGError, match="damaged"):
        load_session(f, list_sessions(f)[0])
    f.close()
