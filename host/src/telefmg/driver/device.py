"""Band and Glove: the lifecycle a user holds in their head (BrainFlow-like).

`dev = telefmg.open(port)` (handshake) -> `dev.start(rate)` -> `dev.read(n)` / `for f in dev.frames()`
-> `dev.stop()` -> `dev.close()`; or use `with`. A Device is a thin facade over a Link (bytes,
reconnect), a CommandChannel (requests and replies) and a StreamReader (frames)."""

from __future__ import annotations

import time
from collections.abc import Iterator
from typing import Any, TypeVar

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import SUPPORTED_PROTOCOL_VERSIONS, MsgType

from .channel import CommandChannel
from .frames import FrameRing, Frames
from .info import RELAXED_FRAMES, RELAXED_MAX_SPREAD, Baseline, DeviceInfo, HostStats
from .link import Link
from .reader import Listener, StreamReader

__all__ = ["Device", "Glove", "handshake"]

D = TypeVar("D", bound="Device")

PING_TOKEN = 0x7E1EF0


def handshake(channel: CommandChannel) -> tuple[DeviceInfo, Baseline]:
    """PING, INFO (checked against the protocol versions this driver speaks), BASELINE."""
    channel.request(MsgType.PING, {"token": PING_TOKEN}, timeout=max(channel.timeout, 1.5))
    try:
        info = DeviceInfo.from_message(channel.request(MsgType.GET_INFO, reply=MsgType.INFO))
    except ValueError as e:
        raise TeleFMGError(ErrorCode.PROTOCOL_VERSION, f"{e}; update the driver (pip install -U telefmg)") from None
    if info.protocol_version not in SUPPORTED_PROTOCOL_VERSIONS:
        newer = info.protocol_version > max(SUPPORTED_PROTOCOL_VERSIONS)
        raise TeleFMGError(
            ErrorCode.PROTOCOL_VERSION,
            f"device speaks protocol v{info.protocol_version}, this driver speaks "
            f"v{', v'.join(map(str, SUPPORTED_PROTOCOL_VERSIONS))}; update the "
            f"{'driver (pip install -U telefmg)' if newer else 'firmware (make flash)'}",
        )
    baseline = Baseline.from_message(channel.request(MsgType.GET_BASELINE, reply=MsgType.BASELINE))
    return info, baseline


class Device:
    """One band or glove on one port, built by open(); thread-safe for one caller plus its reader."""

    def __init__(
        self,
        link: Link,
        channel: CommandChannel,
        info: DeviceInfo,
        baseline: Baseline,
        *,
        buffer_s: float = 120.0,
        low_latency: bool = False,
        reconnect: bool = True,
    ) -> None:
        self.link, self.channel = link, channel
        self.port_url, self.reconnect_enabled = link.url, reconnect
        self._reader = StreamReader(
            link,
            channel,
            info,
            baseline,
            buffer_s=buffer_s,
            low_latency=low_latency,
            reconnect=reconnect,
            rehandshake=lambda: handshake(channel),
        )
        self.rate_hz: int | None = None
        self._closed = False
        channel.reader_error = lambda: self._reader.error
        self._reader.start()

    # ---- what the device said ----
    @property
    def info(self) -> DeviceInfo:
        return self._reader.info

    @property
    def baseline(self) -> Baseline:
        """The newest baseline the device has told of."""
        current = self._reader.assembler.current
        assert current is not None  # the handshake always stores one
        return current

    @property
    def stats(self) -> HostStats:
        return self._reader.stats

    @property
    def logs(self) -> list[str]:
        return self._reader.logs

    @property
    def batching_s(self) -> float:
        """How long the reader gathers bytes before handing frames on (0 when opened low_latency)."""
        return self._reader.coalesce_s

    @property
    def connected(self) -> bool:
        return self._reader.connected

    # ---- commands ----
    def ping(self, token: int = 1) -> float:
        t = time.perf_counter()
        self.channel.request(MsgType.PING, {"token": token})
        return time.perf_counter() - t

    def start(self, rate_hz: int | None = None, oversampling: int = 0) -> int:
        """Start streaming; returns the rate the device acknowledged."""
        rate = int(rate_hz or self.info.rate_default)
        ack = self.channel.request(MsgType.START, {"rate_hz": rate, "oversampling": oversampling})
        self.rate_hz = self._reader.streaming_rate = ack["value"]
        return int(ack["value"])

    def stop(self) -> None:
        self.channel.request(MsgType.STOP)
        self.rate_hz = self._reader.streaming_rate = None

    def capture_baseline(
        self, frames: int = RELAXED_FRAMES, max_spread: int = RELAXED_MAX_SPREAD, timeout: float | None = None
    ) -> Baseline:
        """Relaxed-arm baseline over `frames` scans; TeleFMGError(BASELINE_REFUSED) if the arm moved."""
        rate = self.rate_hz or self.info.rate_default
        timeout = timeout or (frames / rate + 3.0)
        self.channel.capture({"frames": frames, "max_spread": max_spread}, timeout, previous_id=self.baseline.id)
        return self.baseline  # the reader stored it as it passed

    def get_baseline(self) -> Baseline:
        self.channel.request(MsgType.GET_BASELINE, reply=MsgType.BASELINE)
        return self.baseline

    def clear_baseline(self) -> None:
        self.channel.request(MsgType.CLEAR_BASELINE)

    def set_settle_us(self, us: int) -> None:
        self.channel.request(MsgType.SET_SETTLE_US, {"settle_us": us})

    def device_stats(self) -> dict[str, Any]:
        return dict(self.channel.request(MsgType.GET_STATS, reply=MsgType.STATS).fields)

    def reset_stats(self) -> None:
        self.channel.request(MsgType.RESET_STATS)

    # ---- frames ----
    def _refresh_info(self) -> None:
        self._reader.info = DeviceInfo.from_message(self.channel.request(MsgType.GET_INFO, reply=MsgType.INFO))

    def _ring(self) -> FrameRing:
        if self._reader.ring is None:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                "this device was opened with buffer_s=0: frames reach listeners only; open it with a buffer to read()",
            )
        return self._reader.ring

    def raise_if_failed(self) -> None:
        """Raises the reader's error, if it stopped (for callers that only listen, too)."""
        if self._reader.error is not None:
            raise self._reader.error

    def read(self, n: int, timeout: float | None = None) -> Frames:
        """Block until n frames are buffered (or timeout), return up to n, oldest first. Raises the
        reader's error once nothing buffered is left."""
        ring = self._ring()
        deadline = None if timeout is None else time.monotonic() + timeout
        with ring.cond:
            while len(ring) < n and self._reader.error is None:
                left = None if deadline is None else deadline - time.monotonic()
                if left is not None and left <= 0:
                    break
                ring.cond.wait(0.1 if left is None else min(left, 0.1))
        if len(ring) == 0:
            self.raise_if_failed()
        return ring.pop(n)

    def read_available(self) -> Frames:
        ring = self._ring()
        if len(ring) == 0:
            self.raise_if_failed()
        return ring.pop(len(ring))

    def frames(self, timeout: float | None = None) -> Iterator[dict[str, Any]]:
        """Single frames (dicts of plain values) until timeout passes with no data."""
        while True:
            batch = self.read(1, timeout=timeout)
            if len(batch) == 0:
                return
            for part in (batch, self.read_available()):
                for i in range(len(part)):
                    yield part.row(i)

    __iter__ = frames

    def add_listener(self, fn: Listener) -> None:
        """fn(frames) runs in the reader thread for every decoded batch (the low-latency path); frames
        are still buffered for read(). Keep it short: it delays the next read. An exception in fn stops
        the reader and is raised by the next read()."""
        self._reader.listeners.append(fn)

    def remove_listener(self, fn: Listener) -> None:
        self._reader.listeners.remove(fn)

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self.rate_hz and self.connected:
            try:
                self.channel.send(MsgType.STOP)
            except TeleFMGError:
                pass  # the device is gone: nothing to stop
        self._reader.stop()
        self.link.close()

    def __enter__(self: D) -> D:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Glove(Device):
    """The 10-channel data glove (flex sensors on MCP, potentiometers on PIP): the Device lifecycle, no more."""
