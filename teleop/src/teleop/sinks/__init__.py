"""Where hand commands go: a MuJoCo simulation, UDP JSON (docs/TELEOP.md), an LSL outlet, or a ROS 1 / ROS 2
driver (sensor_msgs/JointState); several at once with FanOut."""

from .udp import UdpSink

__all__ = ["UdpSink", "FanOut", "make_sink", "make_sinks"]

SINKS_HELP = "mujoco, udp://HOST:PORT, lsl, ros1:///TOPIC, ros1://HOST:PORT/TOPIC or ros2://TOPIC"


def make_sink(spec: str, hand, ros_home_on_exit: bool = False, **kw):
    """One sink from its spec (SINKS_HELP)."""
    from telefmg.errors import ErrorCode, TeleFMGError

    if spec == "mujoco":
        from .mujoco_sink import MujocoSink

        return MujocoSink(hand, **kw)
    if spec.startswith("udp://"):
        host, _, port = spec[6:].rpartition(":")
        try:
            return UdpSink(host or "127.0.0.1", int(port), hand)
        except ValueError:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"bad UDP sink {spec!r}; use udp://HOST:PORT") from None
    if spec == "lsl":
        from .lsl_sink import LslSink

        return LslSink(hand)
    if spec.startswith("ros1:"):
        from .ros1_sink import Ros1Sink

        return Ros1Sink(spec, hand, home_on_exit=ros_home_on_exit)
    if spec.startswith("ros2:"):
        from .ros2_sink import Ros2Sink

        return Ros2Sink(spec, hand)
    raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"unknown sink {spec!r}; use {SINKS_HELP}")


class FanOut:
    """Several sinks fed the same commands, in the order given."""

    def __init__(self, sinks: list) -> None:
        self.sinks = sinks

    def send(self, q, **kw) -> float:
        t = 0.0
        for s in self.sinks:
            t = s.send(q, **kw)
        return t

    def __getattr__(self, name: str):  # write_gif and the like: the first sink that has it
        for s in self.sinks:
            if hasattr(s, name):
                return getattr(s, name)
        raise AttributeError(name)

    def close(self) -> None:
        for s in self.sinks:
            s.close()


def make_sinks(specs: list[str], hand, **kw):
    """The sinks of repeated --sink options: one sink, or a FanOut of several (each opened in turn; on a
    refusal the ones already open are closed)."""
    sinks: list = []
    try:
        for spec in specs:
            sinks.append(make_sink(spec, hand, **kw))
    except BaseException:
        for s in sinks:
            s.close()
        raise
    return sinks[0] if len(sinks) == 1 else FanOut(sinks)
