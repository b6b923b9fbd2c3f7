"""A noisy line and a band that comes and goes: every request retries within a bounded budget, a lost
BASELINE reply is fetched again, and streaming resumes soon after the port returns."""

import time

import numpy as np
import pytest

import telefmg
from hil_sim.simulator import SimConfig, Simulator
from telefmg.protocol import MsgType

pytestmark = pytest.mark.emulator  # injects faults and watches the emulator's clock

NOISE = "loss=2,flip=1,garbage=2"


@pytest.mark.slow
def test_200_opens_on_a_noisy_line_all_succeed():
    failures = []
    t0 = time.monotonic()
    for seed in range(200):
        try:
            with telefmg.open(f"sim://?seed={seed}&minutes=0.3&faults={NOISE}") as band:
                assert band.info.n == 28
        except telefmg.TeleFMGError as e:
            failures.append((seed, str(e)))
    assert failures == [], failures[:5]
    assert time.monotonic() - t0 < 240


def test_a_lost_baseline_reply_is_fetched_again():
    with Simulator(SimConfig(seed=3, minutes=1, glove=False)) as sim, telefmg.open(sim.port("band")) as band:
        dispatch, lost = band._reader._dispatch, []

        def lose_first_capture_reply(m):
            if m.type == MsgType.BASELINE and m["frames"] == 30 and not lost:
                lost.append(m["id"])  # the reader stores it, but the reply never reaches the waiting caller
                band._reader.assembler.baselines.pop(m["id"], None)
                return
            dispatch(m)

        band._reader._dispatch = lose_first_capture_reply
        band.start(100)
        before = band.baseline.id
        base = band.capture_baseline(30, 400, timeout=1.0)
    assert lost and base.valid and base.id == lost[0] != before and base.frames == 30


def test_streaming_resumes_within_half_a_second_of_each_of_ten_replugs():
    unplugs = ",".join(f"disconnect={1.0 + 1.6 * k:.1f}:0.6" for k in range(10))
    with (
        Simulator(SimConfig(seed=4, minutes=1, faults=unplugs, glove=False)) as sim,
        telefmg.open(sim.port("band")) as band,
    ):
        band.start(100)
        deadline = time.monotonic() + 40
        while band.stats.reconnects < 10 and time.monotonic() < deadline:
            band.read(100, timeout=0.5)
        tail = band.read(50, timeout=3)
        log = sim.fault_logs()["band"]
    assert log["disconnects"] == 10 and band.stats.reconnects == 10
    # each gap runs from the last frame before the unplug to streaming again: the 0.6 s the port was
    # away plus how long the host took once it was back
    late = [round(t1 - t0 - 0.6, 3) for t0, t1 in band.stats.gaps]
    assert max(late) < 0.5, late
    assert len(tail) == 50 and (np.diff(tail.seq) == 1).all()
