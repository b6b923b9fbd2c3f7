"""`--sink ros1:///allegroHand_0/joint_cmd` (master from ROS_MASTER_URI) or `ros1://HOST:PORT/TOPIC`:
sensor_msgs/JointState to a ROS 1 driver such as allegro_hand_ros. rospy comes from Debian and runs
under Debian's own Python, so the messages are published by a bridge process (ros1_bridge.py) that
this sink starts and feeds over a pipe; it checks the master and the topic's type before teleop starts."""

from __future__ import annotations

import os
import select
import struct
import subprocess
import tempfile
import time
from pathlib import Path
from urllib.parse import urlsplit

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["Ros1Sink", "parse_ros1_url", "ros_joint_names", "ROS_PYTHON"]

ROS_PYTHON = "/usr/bin/python3"  # Debian's: python3-rospy installs there
BRIDGE = Path(__file__).with_name("ros1_bridge.py")
START_TIMEOUT_S = 10.0
HEAD = struct.Struct("<dB")


def ros_joint_names(hand, ros: int) -> list[str]:
    """The driver's joint names, in our order (the same: index, middle, ring, thumb, base to tip):
    allegro_hand_ros (ROS 1) `joint_0.0`..`joint_15.0`, Wonik's ROS 2 driver `joint_0_0`..`joint_15_0`."""
    if hand.name == "allegro":
        return [f"joint_{i}.0" if ros == 1 else f"joint_{i}_0" for i in range(len(hand.joint_names))]
    return list(hand.joint_names)


def parse_ros1_url(spec: str) -> tuple[str, str]:
    """(master URI, absolute topic) from ros1:///topic or ros1://host:port/topic."""
    u = urlsplit(spec)
    topic = u.path
    if u.scheme != "ros1" or not topic.strip("/") or u.query or u.fragment:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"bad ROS 1 sink {spec!r}: use ros1:///allegroHand_0/joint_cmd (master from ROS_MASTER_URI) "
            "or ros1://HOST:PORT/allegroHand_0/joint_cmd",
        )
    if u.netloc:
        try:
            port = u.port
        except ValueError:
            port = None
        if not u.hostname or port is None:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT, f"bad ROS 1 master in {spec!r}: give HOST:PORT, e.g. 127.0.0.1:11311"
            )
        return f"http://{u.hostname}:{port}", topic
    master = os.environ.get("ROS_MASTER_URI")
    if not master:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"{spec!r} names no master and ROS_MASTER_URI is not set: use ros1://HOST:PORT/TOPIC",
        )
    return master, topic


class Ros1Sink:
    def __init__(self, spec: str, hand, home_on_exit: bool = False) -> None:
        master, topic = parse_ros1_url(spec)
        if not Path(ROS_PYTHON).exists():  # the bridge itself names a missing rospy and the fix
            raise TeleFMGError(
                ErrorCode.MISSING_EXTRA, f"the ros1 sink needs ROS 1 from Debian ({ROS_PYTHON}): make ros"
            )
        self.hand, self.home_on_exit, self.sent = hand, home_on_exit, 0
        self.names = ros_joint_names(hand, 1)
        lib_topic = topic.rsplit("/", 1)[0] + "/lib_cmd"
        env = dict(os.environ, ROS_MASTER_URI=master)
        host = urlsplit(master).hostname or ""
        if host in ("127.0.0.1", "localhost") and not (env.get("ROS_IP") or env.get("ROS_HOSTNAME")):
            env["ROS_IP"] = "127.0.0.1"  # a loopback master: this node must be reachable there too
        # a file, not a pipe: rospy may log at any time, and a pipe nobody reads would stall the bridge
        self._log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            [ROS_PYTHON, str(BRIDGE), master, topic, lib_topic, ",".join(self.names)],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=self._log,
            env=env,
        )
        line = self._first_line()
        if line != "ready":
            self._kill()
            self._log.close()
            why = line[len("error: ") :] if line.startswith("error: ") else line or "the ROS 1 bridge did not start"
            raise TeleFMGError(ErrorCode.DISCONNECTED, f"ros1 sink: {why}")
        self._body = struct.Struct(f"<{len(self.names)}d")
        assert self.proc.stdin is not None
        self._fd = self.proc.stdin.fileno()

    def _first_line(self) -> str:
        assert self.proc.stdout is not None
        ready, _, _ = select.select([self.proc.stdout], [], [], START_TIMEOUT_S)
        if not ready:
            return f"no answer from the ROS 1 bridge within {START_TIMEOUT_S:g} s (is the master reachable?)"
        return self.proc.stdout.readline().decode(errors="replace").strip()

    def send(self, q, *, seq: int = -1, state: str = "live", angles_deg=None, stamp: float | None = None) -> float:
        stamp = time.time() if stamp is None else stamp
        try:
            os.write(self._fd, HEAD.pack(stamp, 0) + self._body.pack(*q))
        except BrokenPipeError:
            raise TeleFMGError(ErrorCode.DISCONNECTED, f"ros1 sink: the bridge ended ({self._stderr()})") from None
        self.sent += 1
        return time.perf_counter()

    def _stderr(self) -> str:
        """The bridge's last log line, once it has ended."""
        self._kill()
        self._log.seek(0)
        lines = self._log.read().decode(errors="replace").strip().splitlines()
        return lines[-1] if lines else f"exit {self.proc.returncode}"

    def _kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait(timeout=5)

    def close(self) -> None:
        if self.proc.poll() is None:
            if self.home_on_exit:
                os.write(self._fd, HEAD.pack(time.time(), 1))
            assert self.proc.stdin is not None
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._kill()
        self._log.close()
