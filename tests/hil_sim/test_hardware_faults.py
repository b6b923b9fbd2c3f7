"""The emulator's faulty bands (sim://?hw=): each fault reads as the circuit would, through DIAG on the
firmware core, and a bad spec is one line naming the fix."""

import numpy as np
import pytest

import telefmg
from hil_sim.hardware import HardwareFaults, random_faults
from telefmg.errors import TeleFMGError

pytestmark = pytest.mark.emulator

RELAXED = "sim://?scenario=relax&realtime=0&seed=3"


def diag(hw: str = "", url: str = RELAXED) -> dict:
    with telefmg.open(f"{url}&hw={hw}") as band:
        d = band.diagnose()
        band.start(40)
        frames = band.read(20, timeout=10)  # a band with a fault still streams
        assert len(frames) == 20
    return {**d, "stream": frames.raw.astype(int)}


@pytest.mark.parametrize(
    "spec, why",
    [
        ("open:28", "not a channel 0..27"),
        ("melt:3", "unknown kind"),
        ("swap:4-4", "two different channels"),
        ("stuck_bank:2", "one stuck bank, 0 or 1"),
        ("open:3,noisy:3", "carry two faults"),
    ],
)
def test_a_bad_hw_spec_is_refused_with_what_is_allowed(spec, why):
    with pytest.raises(TeleFMGError) as e:
        HardwareFaults.parse(spec)
    assert why in str(e.value) and "open:5" in str(e.value)
    with pytest.raises(TeleFMGError):
        telefmg.open(f"sim://?hw={spec}")


def test_a_healthy_band_reads_its_pull_downs_with_every_bank_off_and_its_stream_with_each_bank():
    d = diag()
    assert d["n_inputs"] == 14 and d["n"] == 28 and d["reads"] == 32 and d["rail"] == 4095
    assert max(d["off"]) == 0  # 4.7 kOhm pull-downs, fully discharged
    level, stream = np.array(d["level"]), d["stream"].mean(0)
    assert np.all(np.abs(level - stream) <= np.maximum(40, 0.1 * stream))  # DIAG reads what a scan reads
    assert max(h - lo for h, lo in zip(d["hi"], d["lo"])) <= 8
    assert max(d["settle_us"]) <= 100  # the firmware's default settle time covers every input
    assert d["elapsed_us"] < 1_000_000


def test_open_short_and_noisy_read_as_their_circuits():
    d = diag("open:4,short:12,noisy:20")
    assert d["level"][4] == 0 and max(d["stream"][:, 4]) == 0  # like an unpressed sensor
    assert d["level"][12] >= 4090 and d["stream"][:, 12].min() >= 4090  # the rail, whenever its bank is on
    assert d["hi"][20] - d["lo"][20] > 40  # 15 mV rms on each sample


def test_a_stuck_bank_powers_both_of_each_pair():
    healthy, stuck = diag(), diag("stuck_bank:1")
    lower = [14 + c for c in range(14)]  # bank 1's channels, by input
    assert np.allclose(stuck["off"], [healthy["level"][c] for c in lower], atol=3)  # bank 1 alone, banks off
    upper_h, upper_s = np.array(healthy["level"][:14]), np.array(stuck["level"][:14])
    assert np.all(upper_s >= upper_h - 3) and (upper_s > upper_h + 50).sum() >= 10  # in parallel


def test_a_swap_exchanges_two_channels():
    healthy, swapped = diag(), diag("swap:3-17")
    assert abs(swapped["level"][3] - healthy["level"][17]) <= 5 and abs(swapped["level"][17] - healthy["level"][3]) <= 5


def test_random_faults_name_distinct_channels_and_at_most_one_stuck_bank():
    rng = np.random.default_rng(0)
    for _ in range(200):
        f = HardwareFaults.parse(random_faults(rng, int(rng.integers(1, 4))))
        assert f
