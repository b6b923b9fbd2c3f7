"""LSL outlets (machine-local discovery only): the hand-command sink and `telefmg stream --lsl`."""

import os
import subprocess

import numpy as np
import pytest

CFG = os.path.join(os.path.dirname(__file__), "lsl_machine_only.cfg")
os.environ["LSLAPICFG"] = CFG  # read when liblsl starts: keep discovery on this machine
pylsl = pytest.importorskip("pylsl")

from teleop.retarget import load_hand  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.sinks.lsl_sink import LslSink  # noqa: E402 (imported after the importorskip/sys.path line above)

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)


def _inlet(name, wait_s=30.0):
    # the stream command starts a Python process, the emulator and a baseline first: on a loaded
    # two-core machine that alone can take more than 10 s
    found = pylsl.resolve_byprop("name", name, 1, wait_s)
    assert found, f"no LSL stream {name} seen"
    return pylsl.StreamInlet(found[0], max_buflen=10)


def test_lsl_sink_publishes_one_channel_per_joint():
    hand = load_hand("allegro")
    sink = LslSink(hand)
    inlet = _inlet("TeleFMG-allegro")
    info = inlet.info()
    ch = info.desc().child("channels").child("channel")
    labels = []
    while not ch.empty():
        labels.append(ch.child_value("label"))
        ch = ch.next_sibling()
    assert labels == hand.joint_names and info.channel_count() == 16
    inlet.open_stream(timeout=5)
    q = np.linspace(0.1, 0.9, 16)
    got = []
    for _ in range(200):
        sink.send(q)
        sample, _ = inlet.pull_sample(timeout=0.05)
        if sample is not None:
            got.append(sample)
        if len(got) >= 3:
            break
    assert got and np.allclose(got[-1], q, atol=1e-6)


def test_stream_lsl_frames_carry_lsl_clock_timestamps(telefmg_cmd):
    proc = subprocess.Popen(
        telefmg_cmd + ["stream", "--port", "sim://?seed=4", "--lsl", "--count", "4000", "--format", "csv"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        inlet = _inlet("TeleFMG")
        chunk, stamps = inlet.pull_chunk(timeout=5.0, max_samples=50)
        for _ in range(50):
            if len(chunk) >= 20:
                break
            more, more_t = inlet.pull_chunk(timeout=0.5, max_samples=50)
            chunk, stamps = chunk + more, stamps + more_t
        assert len(chunk) >= 20 and len(chunk[0]) == 28
        # in LSL's clock (seconds since boot), close to now: not epoch times
        assert abs(np.median(stamps) - pylsl.local_clock()) < 5.0
    finally:
        proc.kill()
        proc.wait()
