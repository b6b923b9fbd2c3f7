"""The band firmware as Cortex-M7 code under QEMU, driven like a real band (`make qemu-test`)."""

import re
import shutil
import time

import numpy as np
import pytest

import telefmg
from hil_sim.qemu import QemuSimulator, default_image, pattern_counts
from telefmg.protocol import Flag

pytestmark = [
    pytest.mark.qemu,
    pytest.mark.emulator,
    pytest.mark.skipif(
        shutil.which("qemu-system-arm") is None or not default_image().exists(),
        reason="needs qemu-system-arm and the image from `make qemu-images`",
    ),
]


def test_500_frames_in_sensor_order_with_a_working_baseline():
    with QemuSimulator(pattern=True) as sim:
        with telefmg.open(sim.port(), timeout=3.0) as band:
            assert band.info.kind == "band" and band.info.link == 3  # UART
            assert band.info.rate_link_max == 20000 * 90 // 100 // 75
            band.start(40)  # the band's default; QEMU's one-byte UARTs carry it with room to spare
            frames = band.read(520, timeout=90)
            assert len(frames) == 520
            assert band.stats.crc_errors == 0 and band.stats.frames_lost == 0
            # a slow feed answer on a loaded host can overrun a slot: the device must then say so
            assert band.stats.sequence_gaps <= band.stats.device_dropped <= 5
            assert (frames.raw == pattern_counts()[None, :]).all()  # every sensor lands in its grid cell
            rate = (len(frames) - 1) / ((frames.t_device_us[-1] - frames.t_device_us[0]) / 1e6)
            assert abs(rate - 40) < 1
            base = band.capture_baseline(50, 10)
            assert np.array_equal(base.mean, pattern_counts().astype(np.float32))
            band.read_available()  # frames buffered while the capture ran
            after = band.read(40, timeout=10)
            new = after.baseline_id == band.baseline.id  # frames scanned before the capture ended keep id 0
            assert new.sum() >= 35 and (after.flags[new] & Flag.BASELINE_APPLIED).all()
            assert (after.calibrated[new] == 0).all()  # raw - baseline of a constant pattern
            assert (after.calibrated[~new] == after.raw[~new]).all()  # no baseline yet: calibrated is raw
            seen = len(band.logs)
            deadline = time.monotonic() + 6  # the firmware logs every 2 s: wait for one from after the reads
            while len(band.logs) == seen and time.monotonic() < deadline:
                band.read(10, timeout=1)
            stats = band.device_stats()
    line = [m for m in band.logs if "stack_high_water" in m][-1]
    used, size = (int(x) for x in re.findall(r"stack_high_water=(\d+) stack_size=(\d+)", line)[0])
    print(f"\nCortex-M7 stack high-water mark: {used} of {size} bytes; device stats {stats}")
    assert 0 < used < size // 2
    # every bank answered, nearly always at the first request (micros() once went back 1 ms at a
    # SysTick wrap, which timed out hundreds of requests per run and now and then a whole bank)
    timeouts, retries = (int(re.findall(rf"{k}=(\d+)", line)[0]) for k in ("feed_timeouts", "feed_retries"))
    assert timeouts == 0 and retries <= 2
    # a slot overrun on a loaded host drops a frame, counted (the same bound as the reads above)
    assert stats["frames_dropped"] <= 5 and stats["rx_crc_errors"] == 0


def test_virtual_forearm_through_the_sensor_feed():
    with QemuSimulator() as sim:
        with telefmg.open(sim.port(), timeout=3.0) as band:
            band.start(50)
            frames = band.read(100, timeout=60)
            seen = len(band.logs)
            deadline = time.monotonic() + 6
            while len(band.logs) == seen and time.monotonic() < deadline:
                band.read(10, timeout=1)
    assert len(frames) == 100
    timeouts = max(int(re.findall(r"feed_timeouts=(\d+)", m)[0]) for m in band.logs if "feed_timeouts" in m)
    assert timeouts == 0  # every bank's feed answer came: all of it is live forearm data
    assert frames.raw.min() > 0 and frames.raw.max() < 4095 and len(np.unique(frames.raw[0])) > 20


def test_diag_on_the_cortex_m7_reads_a_faulty_band_as_the_native_core_does():
    from hil_sim.simulator import SimConfig

    with QemuSimulator(SimConfig(scenario="relax", hw="short:12,stuck_bank:1")) as sim:
        with telefmg.open(sim.port(), timeout=3.0) as band:
            assert band.info.protocol_version == 3
            d = band.diagnose()
    assert d["n_inputs"] == 14 and d["n"] == 28 and d["rail"] == 4095
    assert d["level"][12] >= 4090  # the shorted sensor reads the rail with its bank on
    lower = d["level"][14:]  # bank 1 stuck on: with every bank off each input reads bank 1's sensor
    assert all(abs(off - lv) <= max(40, 0.15 * lv) for off, lv in zip(d["off"], lower))
    assert sum(off >= 40 for off in d["off"]) >= 10
