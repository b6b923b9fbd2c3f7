"""`telefmg sim` end to end: a separate process, its pty, the host driver."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import telefmg

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)


@pytest.fixture
def sim_process():
    p = subprocess.Popen(
        [str(Path(sys.executable).with_name("telefmg")), "sim", "--seed", "4"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    ports = {}
    for _ in range(2):
        line = p.stdout.readline().strip()
        name, _, port = line.partition(": ")
        ports[name] = port
    yield ports
    p.terminate()
    p.wait(timeout=10)


def test_sim_prints_ports_and_streams_1000_frames_at_rate(sim_process):
    assert set(sim_process) == {"band", "glove"}
    rate = 200
    with telefmg.open(sim_process["band"]) as band:
        assert band.info.kind == "band"
        band.start(rate)
        first = band.read(1, timeout=5)
        frames = band.read(1200, timeout=15)
        stats = band.stats
    assert len(frames) == 1200
    assert stats.crc_errors == 0 and stats.sequence_gaps == 0 and stats.frames_lost == 0
    assert (np.diff(frames.seq) == 1).all() and frames.seq[0] == first.seq[0] + 1
    device_rate = (len(frames) - 1) / ((frames.t_device_us[-1] - frames.t_device_us[0]) / 1e6)
    # by the frames' own arrival times, each end taken at its quickest frames: a loaded machine reads any one
    # frame late (by 80 ms seen in CI), so the first and last arrivals alone misstate the pace
    device_s = frames.t_device_us / 1e6
    lag = frames.t_arrival - device_s
    arrival_span = device_s[-1] - device_s[0] + lag[-200:].min() - lag[:200].min()
    host_rate = (len(frames) - 1) / arrival_span
    assert abs(device_rate - rate) / rate < 0.01
    assert abs(host_rate - rate) / rate < 0.01
    assert frames.raw.shape == (1200, 28) and frames.raw.std(0).min() > 0  # every sensor is alive


def test_glove_port_is_a_glove(sim_process):
    with telefmg.open(sim_process["glove"]) as glove:
        assert glove.info.kind == "glove" and glove.info.n == 10
        glove.start(50)
        assert len(glove.read(20, timeout=5)) == 20
