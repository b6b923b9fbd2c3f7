"""Each injected fault: the host's count of lost or corrupt frames equals what the sim says it did."""

import numpy as np
import pytest

import telefmg
from hil_sim.simulator import SimConfig, Simulator
from telefmg import ErrorCode, TeleFMGError

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)

RATE = 400


def run(faults, seconds=2.5, rate=RATE):
    # The test holds the emulator itself: its fault log is the truth the host's counts are checked on.
    with Simulator(SimConfig(seed=5, faults=faults, glove=False)) as sim, telefmg.open(sim.port("band")) as band:
        band.start(rate)
        frames = band.read(int(rate * seconds), timeout=seconds + 5)
        band.stop()
        extra = band.read(rate, timeout=0.3)
        frames = telefmg.Frames.concat([frames, extra], 28)
        log = sim.devices["band"].injector.log
        dev_stats = band.device_stats()
        return frames, band.stats, log, dev_stats


@pytest.mark.parametrize("spec", ["loss=3", "flip=3", "loss=2,flip=2"])
def test_corruption_counts_match_and_stream_recovers(spec):
    frames, host, log, _ = run(spec)
    assert log.data_frames_damaged > 10
    assert host.frames_lost == log.data_frames_damaged
    assert host.crc_errors == log.data_frames_damaged + log.other_frames_damaged + log.garbage_bursts
    received = set(frames.seq.tolist())
    last = frames.seq.max()
    for s in log.damaged_seqs:  # the frame after each damaged one arrived intact
        if s < last:
            assert s not in received and (s + 1) in received or (s + 1) in log.damaged_seqs


def test_garbage_bursts_cost_no_data():
    frames, host, log, _ = run("garbage=5")
    assert log.garbage_bursts > 10
    assert host.crc_errors == log.garbage_bursts
    assert host.frames_lost == 0 and (np.diff(frames.seq) == 1).all()


def test_stall_makes_the_device_drop_whole_frames_and_say_so():
    frames, host, log, dev = run("stall=400@1", seconds=3)
    assert log.stalls >= 2
    assert dev["frames_dropped"] > 0
    assert host.device_dropped == dev["frames_dropped"]
    assert host.frames_lost == 0 and host.crc_errors == 0


def test_host_that_stops_reading_costs_counted_frames():
    frames, host, log, dev = run("noread=1:0.6", seconds=3)
    assert log.noread_periods == 1
    assert dev["frames_dropped"] > 0 and host.device_dropped == dev["frames_dropped"]
    flagged = frames.flags & telefmg.protocol.Flag.OVERFLOW
    assert flagged.any()


def test_bluetooth_throttle_refuses_rates_that_do_not_fit():
    with telefmg.open("sim://?seed=6&faults=throttle=bt") as band:
        assert band.info.link == 2 and band.info.rate_link_max == 138
        with pytest.raises(TeleFMGError) as e:
            band.start(1000)
        assert e.value.code == ErrorCode.RATE_REFUSED and "138 Hz" in str(e.value)
        band.start(100)
        frames = band.read(200, timeout=5)
        assert len(frames) == 200 and band.stats.frames_lost == 0 and band.stats.device_dropped == 0


def test_unplug_mid_stream_reconnects_records_the_gap_and_resumes():
    with telefmg.open("sim://?seed=7&faults=disconnect=1.5:1", reconnect=True) as band:
        band.start(100)
        before = band.read(100, timeout=5)
        after = band.read(300, timeout=10)
        assert band.stats.reconnects == 1
        assert len(band.stats.gaps) == 1
        t0, t1 = band.stats.gaps[0]
        assert 0.5 < t1 - t0 < 5
        assert len(before) == 100 and len(after) == 300
        assert band.rate_hz == 100
        tail = band.read(50, timeout=3)
        assert len(tail) == 50 and (np.diff(tail.seq) == 1).all()


def test_a_lost_baseline_is_asked_for_at_a_bounded_rate_and_frames_are_calibrated_again():
    from telefmg.protocol import MsgType

    with telefmg.open("sim://?seed=6") as band:
        band.start(RATE)
        band.capture_baseline(40, 400)
        mean = band.baseline.mean.copy()
        asked, send = [], band.channel.send
        lose = [True]

        def lossy_send(kind, *a, **k):  # the requests (so their answers) are lost while lose[0]
            if kind == MsgType.GET_BASELINE:
                asked.append(kind)
                if lose[0]:
                    return None
            return send(kind, *a, **k)

        band.channel.send = lossy_send
        band._reader.assembler.baselines.clear()  # as if the BASELINE message had been lost on the wire
        band.read(RATE, timeout=5)  # 1 s of frames with no baseline known
        lost_phase = len(asked)
        lose[0] = False
        frames = band.read(RATE, timeout=5)
        band.stop()
    assert 1 <= lost_phase <= 3  # at most once per half second, not once per batch
    late = frames.baseline_id == band.baseline.id
    assert np.allclose(frames.calibrated[late][-50:], frames.raw[late][-50:] - mean)


def test_several_stalls_in_one_spec_each_happen():
    frames, host, log, dev = run("stall=300@1,stall=150@0.7", seconds=3)
    assert log.stalls >= 5  # about 3 of the first and 4 of the second in 3 s, merged where they overlap
    assert host.device_dropped == dev["frames_dropped"] > 0 and host.frames_lost == 0


def test_overlapping_unplugs_are_refused():
    with pytest.raises(TeleFMGError, match="still unplugged"):
        telefmg.open("sim://?faults=disconnect=1:2,disconnect=2:1")
