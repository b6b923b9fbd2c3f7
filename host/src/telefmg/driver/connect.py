"""`telefmg.open(port)`: the link, the handshake, and the class the device says it is (Band or Glove)."""

from __future__ import annotations

from typing import Any

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import DeviceKind

from .band import Band
from .byte_decoding import StreamDecoder
from .channel import CommandChannel
from .device import Device, Glove, handshake
from .link import Link, PortLost

__all__ = ["open", "open_band"]


def open(port: str, *, timeout: float = 1.0, **kwargs: Any) -> Device:  # noqa: A001 (mirrors io.open / serial naming)
    """Open a band or glove on any pyserial URL or device path; returns a Band or a Glove."""
    link = Link(port)
    channel = CommandChannel(link, timeout)
    decoder = StreamDecoder(0)  # until the reader runs, the channel reads replies off the link itself

    def pump() -> None:
        try:
            data = link.read()
        except PortLost as e:
            raise TeleFMGError(ErrorCode.DISCONNECTED, f"{e} during the handshake") from None
        for m in decoder.feed(data).messages if data else ():
            channel.deliver(m)

    channel.pump = pump
    try:
        info, baseline = handshake(channel)
    except BaseException:
        link.close()
        raise
    finally:
        channel.pump = None
    cls = Glove if info.device_kind == DeviceKind.GLOVE else Band
    return cls(link, channel, info, baseline, **kwargs)


def open_band(port: str, **kwargs: Any) -> Band:
    """open(port) for what only a band does (its own model, ANGLES): a glove there is refused, named."""
    device = open(port, **kwargs)
    if not isinstance(device, Band):
        device.close()
        kind = device.info.kind
        raise TeleFMGError(ErrorCode.DEVICE_KIND, f"{port} is a {kind}, not the band: give the band's port")
    return device
