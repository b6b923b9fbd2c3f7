"""The band over Bluetooth (HC-05 on Serial1, 115200 8N1): the emulated link drains the core's transmit
buffer at the UART's rate and offers the space the Teensy port's Serial1 has. With the core's default
buffer (63 bytes free at most) no 75-byte DATA frame ever fits; with the port's 512 none is dropped."""

import numpy as np
import pytest

import telefmg
from hil_sim.devices import BT_TX_SPACE
from hil_sim.simulator import SimConfig, Simulator
from telefmg.protocol import MsgType, encode_frame
from telefmg.protocol.batch import data_encoded_len

pytestmark = pytest.mark.emulator  # holds the emulator to set the link's buffer


def stream_virtual(space: int, rate: int, seconds: float = 3.0) -> dict:
    """The band on the memory link, START sent, run in virtual time; the device's counters."""
    sim = Simulator(SimConfig(seed=2, faults="throttle=bt", realtime=False, link="memory", glove=False))
    band = sim.devices["band"]
    band.dev.set_tx_capacity(space)
    band.endpoint.inbox.append(encode_frame(MsgType.START, {"rate_hz": rate, "oversampling": 0}))
    for t in np.arange(0.01, seconds, 0.01):
        sim.step(float(t))
        band.endpoint.outbox.clear()
    stats = band.dev.stats()
    sim.stop()
    return stats


def test_a_data_frame_needs_more_than_the_default_serial1_buffer():
    assert data_encoded_len(28) + 1 == 75 > 63  # with its delimiter


def test_the_default_63_bytes_drop_every_band_frame():
    stats = stream_virtual(63, 138)
    assert stats["frames_scanned"] > 300 and stats["frames_sent"] == 0
    assert stats["frames_dropped"] == stats["frames_scanned"]


def test_the_ports_buffer_carries_the_highest_rate_without_a_drop():
    stats = stream_virtual(BT_TX_SPACE, 138)
    assert stats["frames_scanned"] > 300 and stats["frames_dropped"] == 0
    assert stats["frames_sent"] == stats["frames_scanned"]


def test_the_driver_streams_over_bluetooth_at_the_link_maximum():
    with Simulator(SimConfig(seed=3, faults="throttle=bt", glove=False)) as sim, telefmg.open(sim.port("band")) as band:
        assert band.info.link.name == "BLUETOOTH"
        rate = band.start(band.info.rate_link_max)
        frames = band.read(3 * rate, timeout=8)
        stats = band.device_stats()
    assert rate == 138 and len(frames) == 3 * rate
    assert band.stats.device_dropped == 0 and band.stats.frames_lost == 0 and stats["frames_dropped"] == 0
