# mypy: disable-error-code="type-arg"
# (Cyclone DDS's sequence[...] is a runtime type constructor, not a typing generic)
"""ROS 2's sensor_msgs/msg/JointState and the two messages inside it, as DDS types under ROS 2's own
type names (rosidl's `pkg::msg::dds_::Name_`), field for field as in their .msg files:
builtin_interfaces/Time (int32 sec, uint32 nanosec), std_msgs/Header (stamp, string frame_id),
sensor_msgs/JointState (header, string[] name, float64[] position, velocity, effort).
Imported only by the ros2 sink (it needs cyclonedds); no `from __future__ import annotations` here:
Cyclone DDS reads the field types from the class annotations themselves."""

from dataclasses import dataclass

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint32

__all__ = ["Time", "Header", "JointState"]


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32
    nanosec: uint32


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time
    frame_id: str


@dataclass
class JointState(IdlStruct, typename="sensor_msgs::msg::dds_::JointState_"):
    header: Header
    name: sequence[str]
    position: sequence[float64]
    velocity: sequence[float64]
    effort: sequence[float64]
