"""`--sink ros2://allegroHand/joint_cmd`: sensor_msgs/msg/JointState over DDS with Cyclone DDS (PyPI
`cyclonedds`, its C library inside), wire-compatible with ROS 2: topic `rt/<topic>`, the ROS 2 type
names, XCDR1 (what rmw_cyclonedds_cpp and rmw_fastrtps send), QoS as Wonik's driver subscribes
(rclcpp's default with depth 1: reliable, keep last 1, volatile). ROS_DOMAIN_ID is honoured."""

from __future__ import annotations

import os
import time
from typing import Any, cast

from telefmg.errors import ErrorCode, TeleFMGError

from .ros1_sink import ros_joint_names

__all__ = ["Ros2Sink", "parse_ros2_url", "ros2_qos"]


def parse_ros2_url(spec: str) -> str:
    """The ROS 2 topic (no leading slash) of ros2://TOPIC."""
    topic = spec[len("ros2://") :].strip("/")
    if not spec.startswith("ros2://") or not topic or any(c in topic for c in "?#: ") or "//" in topic:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"bad ROS 2 sink {spec!r}: use ros2://allegroHand/joint_cmd (a topic name)"
        )
    return topic


def _cyclonedds():
    try:
        import cyclonedds  # noqa: F401
    except ImportError:
        raise TeleFMGError(
            ErrorCode.MISSING_EXTRA, "the ros2 sink needs cyclonedds: make ros (or pip install 'telefmg-teleop[ros2]')"
        ) from None


def ros2_qos():
    from cyclonedds.core import Policy, Qos
    from cyclonedds.util import duration

    return Qos(
        Policy.Reliability.Reliable(duration(milliseconds=100)),
        Policy.History.KeepLast(1),
        Policy.Durability.Volatile,
        Policy.DataRepresentation(use_cdrv0_representation=True),
    )


class Ros2Sink:
    def __init__(self, spec: str, hand) -> None:
        topic = parse_ros2_url(spec)
        _cyclonedds()
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.topic import Topic

        domain = os.environ.get("ROS_DOMAIN_ID", "0")
        if not domain.isdigit() or int(domain) > 232:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"ROS_DOMAIN_ID={domain!r}: a whole number 0..232")
        from .ros2_types import Header, JointState, Time

        self.Time, self.Header, self.JointState = Time, Header, cast(Any, JointState)  # fields: DDS sequences
        self.names, self.hand, self.sent = ros_joint_names(hand, 2), hand, 0
        self.participant = DomainParticipant(int(domain))
        qos = ros2_qos()
        self.writer = DataWriter(
            self.participant, Topic(self.participant, f"rt/{topic}", self.JointState, qos=qos), qos=qos
        )

    def send(self, q, *, seq: int = -1, state: str = "live", angles_deg=None, stamp: float | None = None) -> float:
        stamp = time.time() if stamp is None else stamp
        sec, nanosec = divmod(round(stamp * 1e9), 1_000_000_000)
        header = self.Header(self.Time(sec, nanosec), "")
        self.writer.write(self.JointState(header, self.names, [float(x) for x in q], [], []))
        self.sent += 1
        return time.perf_counter()

    def close(self) -> None:
        time.sleep(0.1)  # reliable delivery of the last samples before the participant goes
