"""The ROS sinks against real middleware on loopback: Debian's rosmaster and a real rospy subscriber
(ROS 1), a Cyclone DDS reader with ROS 2's type name and QoS, and the raw CDR bytes decoded by hand
from the message definitions (ROS 2). Each run also sends to a UDP sink: the same frames' commands
must be the same numbers in both."""

import bisect
import json
import os
import shutil
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from loopback import free_port, wait_listening

pytestmark = pytest.mark.emulator
CLI = [str(Path(sys.executable).with_name("telefmg"))]
ROS_PYTHON = "/usr/bin/python3"
LISTENER = Path(__file__).with_name("ros1_listener.py")
ROS1_NAMES = [f"joint_{i}.0" for i in range(16)]
needs_ros1 = pytest.mark.skipif(
    shutil.which("rosmaster") is None, reason="needs Debian's ROS 1 (tools/system-deps.sh test installs it)"
)


def bridges(master: str) -> bytes:
    """The ROS 1 bridge processes still running for this master (other tests run their own)."""
    return subprocess.run(["pgrep", "-f", f"ros1_bridge.py.*{master}"], capture_output=True).stdout


class UdpCatcher:
    """Every UDP command datagram, by its frame's arrival time."""

    def __init__(self) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.port, self.msgs, self._stop = self.sock.getsockname()[1], [], False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self._stop:
            try:
                self.msgs.append(json.loads(self.sock.recv(65536)))
            except TimeoutError:
                continue

    def stop(self) -> list[dict]:
        time.sleep(0.3)
        self._stop = True
        self.thread.join()
        self.sock.close()
        return self.msgs


def teleop(sink: str, udp_port: int, env=None, duration=5) -> subprocess.CompletedProcess:
    return subprocess.run(
        CLI
        + ["teleop", "--port", "sim://?seed=3", "--hand", "allegro", "--sink", sink]
        + ["--sink", f"udp://127.0.0.1:{udp_port}", "--duration", str(duration)],
        capture_output=True,
        text=True,
        timeout=90,
        env=env,
    )


def check_against_udp(received: list[dict], udp: list[dict], names: list[str]) -> None:
    """received: (stamp, names, positions) of each ROS message. Same numbers as UDP's for the same frames,
    stamps rising, >= 95 % of the frames there once the reader is matched (what is sent before the
    middleware's discovery finishes reaches no one: longer on a loaded machine), and the stop rule
    (hold, ease open) last."""
    assert received, "no message reached the reader"
    first = received[0][0]
    assert first - udp[0]["t"] < 3.0  # discovery within a few seconds
    frames = [m for m in udp if m["seq"] >= 0 and m["t"] >= first - 5e-6]
    assert len(frames) >= 100, len(frames)
    times = [m["t"] for m in udp]  # one stamp per command, the same in every sink
    matched = 0
    for stamp, got_names, pos in received:
        assert got_names == names and len(pos) == 16
        k = bisect.bisect_left(times, stamp - 5e-6)
        m = udp[k] if k < len(times) and abs(times[k] - stamp) <= 5e-6 else None
        if m is not None and m["seq"] >= 0:
            want = list(m["joints"].values())
            assert max(abs(a - b) for a, b in zip(pos, want)) <= 1e-9
            matched += 1
    assert matched >= 0.95 * len(frames), (matched, len(frames))
    stamps = [s for s, _, _ in received]
    assert all(b > a for a, b in zip(stamps, stamps[1:]))
    assert udp[-1]["state"] == "open" and udp[-1]["seq"] == -1  # the stop rule's messages came last
    last_frame = max(i for i, m in enumerate(udp) if m["seq"] >= 0)
    assert {m["state"] for m in udp[last_frame + 1 :]} <= {"live", "hold", "easing", "open"}
    assert max(abs(a - b) for a, b in zip(received[-1][2], udp[-1]["joints"].values())) <= 1e-9  # ends open too


@pytest.fixture
def rosmaster():
    port = free_port()
    master = subprocess.Popen(
        ["rosmaster", "--core", "-p", str(port)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1")
    wait_listening(port, 15, "rosmaster", every_s=0.1)
    yield port, env
    master.terminate()
    master.wait(timeout=10)


@needs_ros1
def test_ros1_sink_publishes_joint_states_a_real_rospy_subscriber_receives(rosmaster, tmp_path):
    port, env = rosmaster
    topic = "/allegroHand_0/joint_cmd"
    received = tmp_path / "received.jsonl"  # a file, not a pipe: an unread pipe would stall the subscriber
    with received.open("w") as out:
        listener = subprocess.Popen([ROS_PYTHON, str(LISTENER), topic], stdout=out, text=True, env=env)
        try:
            deadline = time.monotonic() + 15
            while "ready" not in received.read_text():
                assert time.monotonic() < deadline and listener.poll() is None, "the rospy subscriber did not start"
                time.sleep(0.05)
            udp = UdpCatcher()
            r = teleop(f"ros1://127.0.0.1:{port}{topic}", udp.port)
            assert r.returncode == 0, r.stderr[-2000:]
            msgs = udp.stop()
            time.sleep(0.5)
        finally:
            listener.terminate()
            listener.wait(timeout=10)
    rows = [json.loads(line) for line in received.read_text().splitlines() if line.startswith("{")]
    assert rows and all(r["velocity"] == [] and r["effort"] == [] for r in rows)
    check_against_udp([(r["stamp"], r["name"], r["position"]) for r in rows], msgs, ROS1_NAMES)
    assert not bridges(f"http://127.0.0.1:{port}")  # nothing left running


@needs_ros1
@pytest.mark.parametrize("case", ["unreachable master", "wrong type on the topic", "bad url", "no master named"])
def test_ros1_sink_bad_setups_fail_in_one_clear_line_within_10_s(rosmaster, case):
    port, env = rosmaster
    publisher = None
    if case == "unreachable master":
        sink, words = f"ros1://127.0.0.1:{free_port()}/allegroHand_0/joint_cmd", "no ROS master answers"
    elif case == "wrong type on the topic":
        code = (
            "import rospy, time; from std_msgs.msg import String; rospy.init_node('other', disable_signals=True); "
            "p = rospy.Publisher('/allegroHand_0/joint_cmd', String, queue_size=1); "
            "print('up', flush=True); time.sleep(60)"
        )
        publisher = subprocess.Popen([ROS_PYTHON, "-c", code], stdout=subprocess.PIPE, text=True, env=env)
        assert publisher.stdout.readline().strip() == "up"
        sink, words = f"ros1://127.0.0.1:{port}/allegroHand_0/joint_cmd", "already carries std_msgs/String"
    elif case == "bad url":
        sink, words = "ros1://127.0.0.1/allegroHand_0/joint_cmd", "give HOST:PORT"
    else:
        env = {k: v for k, v in env.items() if k != "ROS_MASTER_URI"}
        sink, words = "ros1:///allegroHand_0/joint_cmd", "ROS_MASTER_URI is not set"
    try:
        t0 = time.monotonic()
        r = subprocess.run(
            CLI + ["teleop", "--port", "sim://", "--sink", sink, "--duration", "2"],
            capture_output=True,
            text=True,
            timeout=30,
            env=env,
        )
        took = time.monotonic() - t0
    finally:
        if publisher is not None:
            publisher.terminate()
            publisher.wait(timeout=10)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and words in lines[0], r.stderr
    assert took < 10
    host_port = sink.split("/")[2]  # empty for ros1:///TOPIC
    if ":" in host_port:  # a bridge was started for this master: it is gone
        assert not bridges(f"http://{host_port}")


RAW: list[bytes] = []


def _raw_type():
    """JointState under ROS 2's type name whose samples also keep their serialized bytes (decoded by
    hand in the test below, so a type only our own reader understood could not pass)."""
    from teleop.sinks import ros2_types

    class RawJointState(ros2_types.JointState):
        @classmethod
        def deserialize(cls, data, has_header=True, use_version_2=None):
            RAW.append(bytes(data))
            return ros2_types.JointState.deserialize(data, has_header=has_header, use_version_2=use_version_2)

    return RawJointState


def _ros2_reader(topic: str, keep_raw: bool):
    """A Cyclone DDS reader with ROS 2's type name and the driver's QoS."""
    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic

    from teleop.sinks.ros2_sink import ros2_qos
    from teleop.sinks.ros2_types import JointState

    dp = DomainParticipant(int(os.environ.get("ROS_DOMAIN_ID", "0")))
    qos = ros2_qos()
    topic_ = Topic(dp, f"rt/{topic}", JointState, qos=qos)
    # the driver's QoS, but a reader's own history deep enough that a test thread stalled by a loaded
    # machine for a frame or two (KeepLast(1) keeps only the newest) still sees every sample
    reader = DataReader(dp, topic_, qos=qos + Qos(Policy.History.KeepLast(1000)))
    if keep_raw:  # the same topic and type; each sample's bytes kept as they are read
        topic_.data_type = _raw_type()
    return reader, RAW


def _collect(reader, until: threading.Event) -> list:
    samples = []
    while not until.is_set():
        samples += [s for s in reader.take(N=64) if hasattr(s, "header")]
        time.sleep(0.002)
    return samples + [s for s in reader.take(N=256) if hasattr(s, "header")]


def _run_ros2(topic: str, keep_raw: bool):
    reader, raw = _ros2_reader(topic, keep_raw)
    udp, done, box = UdpCatcher(), threading.Event(), []
    t = threading.Thread(target=lambda: box.append(_collect(reader, done)))
    t.start()
    r = teleop(f"ros2://{topic}", udp.port)
    time.sleep(0.5)
    done.set()
    t.join()
    assert r.returncode == 0, r.stderr[-2000:]
    return box[0], raw, udp.stop()


def test_ros2_sink_reaches_a_reader_with_the_ros2_type_and_qos():
    topic = f"allegroHand_{os.getpid()}/joint_cmd"  # not another run's
    samples, _, udp = _run_ros2(topic, keep_raw=False)
    names = [f"joint_{i}_0" for i in range(16)]
    rows = [(s.header.stamp.sec + s.header.stamp.nanosec * 1e-9, list(s.name), list(s.position)) for s in samples]
    assert all(s.velocity == [] and s.effort == [] and s.header.frame_id == "" for s in samples)
    check_against_udp(rows, udp, names)


def _cdr_decode_joint_state(data: bytes) -> dict:
    """sensor_msgs/JointState from its XCDR1 little-endian bytes, by hand: a 4-byte encapsulation header
    (0x0001, options), then each field aligned to its own size from the start of the payload."""
    assert data[:2] == b"\x00\x01", data[:4].hex()  # CDR_LE: what ROS 2's RMW layers send
    body, pos = data[4:], 0

    def take(fmt: str):
        nonlocal pos
        size = struct.calcsize(fmt)
        pos = (pos + size - 1) // size * size
        (v,) = struct.unpack_from("<" + fmt, body, pos)
        pos += size
        return v

    def string() -> str:
        nonlocal pos
        n = take("I")  # length with the terminating NUL
        s = body[pos : pos + n - 1].decode()
        assert body[pos + n - 1] == 0
        pos += n
        return s

    out = {"sec": take("i"), "nanosec": take("I"), "frame_id": string()}
    out["name"] = [string() for _ in range(take("I"))]
    for field in ("position", "velocity", "effort"):
        out[field] = [take("d") for _ in range(take("I"))]
    assert pos == len(body) or body[pos:].strip(b"\x00") == b""
    return out


def test_ros2_samples_decode_by_hand_from_the_message_definition():
    topic = f"allegroHand_raw{os.getpid()}/joint_cmd"
    samples, raw, udp = _run_ros2(topic, keep_raw=True)
    decoded = [_cdr_decode_joint_state(b) for b in raw]
    decoded = [d for d in decoded if d["name"]]  # a dispose at the end carries the key only
    assert len(decoded) >= len(samples) > 150
    rows = [(d["sec"] + d["nanosec"] * 1e-9, d["name"], d["position"]) for d in decoded]
    assert all(d["velocity"] == [] and d["effort"] == [] and d["frame_id"] == "" for d in decoded)
    check_against_udp(rows, udp, [f"joint_{i}_0" for i in range(16)])
