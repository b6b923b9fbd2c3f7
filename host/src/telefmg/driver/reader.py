"""The background reader of one device: link bytes -> StreamDecoder -> FrameAssembler -> listeners and
the frame ring; replies go to the command channel. A lost port is reopened and the handshake redone;
any other failure stops the reader and is handed to whoever reads next."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import Message, MsgType

from .band_model import AngleStream, upload_blob
from .byte_decoding import FrameAssembler, StreamDecoder
from .channel import CommandChannel
from .frames import FrameRing, Frames
from .info import Baseline, DeviceInfo, HostStats
from .link import Link, PortLost

__all__ = ["StreamReader"]

COALESCE_S = 0.05  # batching unless low_latency (infer, teleop): 20 wake-ups a second
BASELINE_ASK_EVERY_S = 0.5  # a BASELINE message that was lost is asked for again at most this often

Listener = Callable[[Frames], None]


@dataclass
class Restore:
    """What the host set on the band that an unplug (a power cycle) loses: an uploaded model, kept in
    its RAM, and the output selection; set again after each reconnect, before streaming restarts."""

    blob: bytes | None = None
    model_id: int = 0  # the id the band acknowledged for blob

    def apply(self, channel: CommandChannel, before: DeviceInfo, info: DeviceInfo) -> DeviceInfo:
        """before: what the band said before it was lost; info: what it says now."""
        changed = False
        if self.blob is not None and info.model_id != self.model_id:
            upload_blob(channel, self.blob)
            changed = True
        if before.output != info.output:
            channel.request(MsgType.SET_OUTPUT, {"output": before.output})
            changed = True
        if changed:
            info = DeviceInfo.from_message(channel.request(MsgType.GET_INFO, reply=MsgType.INFO))
        return info


class StreamReader:
    def __init__(
        self,
        link: Link,
        channel: CommandChannel,
        info: DeviceInfo,
        baseline: Baseline,
        *,
        buffer_s: float,
        low_latency: bool,
        reconnect: bool,
        rehandshake: Callable[[], tuple[DeviceInfo, Baseline]],
    ) -> None:
        self.link, self.channel, self.info = link, channel, info
        self.stats = HostStats()
        self.decoder = StreamDecoder(info.n)
        self.assembler = FrameAssembler(info.grid_shape, self.stats)
        self.assembler.add_baseline(baseline)
        self.ring = FrameRing(max(1024, int(buffer_s * 1000)), info.n, info.grid_shape) if buffer_s > 0 else None
        self.listeners: list[Listener] = []
        self.angles = AngleStream()  # the band's own model's output, when it sends ANGLES
        self.logs: list[str] = []
        self.error: TeleFMGError | None = None
        self.connected = True
        self.streaming_rate: int | None = None  # restarted at this rate after a reconnect
        self.restore = Restore()  # what else a reconnect sets again before that START
        self.last_frame_t: float | None = None  # host time of the newest frame
        self.coalesce_s = 0.0 if low_latency else COALESCE_S
        self._reconnect, self._rehandshake = reconnect, rehandshake
        self._baseline_asked_at = -1e9
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"telefmg-reader-{link.url}", daemon=True)

    def start(self) -> None:
        self._thread.start()

    def pump_once(self) -> None:
        """Read what the link has and dispatch it (the reader's step; also the handshake's)."""
        data = self.link.read(self.coalesce_s if self.channel.pump is None else 0.0)
        if data:
            self.ingest(data, time.time())

    def ingest(self, data: bytes, t_arrival: float) -> None:
        self.stats.bytes += len(data)
        d = self.decoder.feed(data)
        self.stats.crc_errors += d.corrupt
        self.stats.resyncs += d.corrupt
        for m in d.messages:
            if m.type == MsgType.ANGLES:
                self.angles.push(m, t_arrival)
            else:
                self._dispatch(m)
        if len(d.batch):
            frames, missing = self.assembler.build(d.batch, t_arrival)
            self.last_frame_t = float(frames.t_host[-1])
            if missing:
                self._ask_baseline()
            for fn in list(self.listeners):
                fn(frames)  # in this thread, right after decoding: the low-latency path
            if self.ring is not None:
                self.ring.push(frames)
                self.stats.host_overwritten = self.ring.overwritten

    def _dispatch(self, m: Message) -> None:
        if m.type == MsgType.LOG:
            self.logs.append(m["text"])
            return
        if m.type == MsgType.BASELINE:
            self.assembler.add_baseline(Baseline.from_message(m))
        self.channel.deliver(m)

    def _ask_baseline(self) -> None:
        now = time.monotonic()
        if now - self._baseline_asked_at > BASELINE_ASK_EVERY_S:
            self._baseline_asked_at = now
            self.channel.send(MsgType.GET_BASELINE)  # the reply lands in _dispatch

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self.pump_once()
            except (PortLost, TeleFMGError) as e:
                if self._stop.is_set():
                    return
                if isinstance(e, TeleFMGError) and e.code != ErrorCode.DISCONNECTED:
                    self._fail(e)
                    return
                if not self._reconnect:
                    self.connected = False
                    self._fail(TeleFMGError(ErrorCode.DISCONNECTED, f"{e}; reconnecting is off"))
                    return
                self._reconnect_link()
            except Exception as e:  # a bug here or in a listener: stop and tell the caller, never go quiet
                self._fail(TeleFMGError(ErrorCode.STREAM_FAILED, f"the reader stopped: {type(e).__name__}: {e}"))
                return

    def _fail(self, err: TeleFMGError) -> None:
        self.error = err
        if self.ring is not None:
            with self.ring.cond:
                self.ring.cond.notify_all()

    def _reconnect_link(self) -> None:
        # The gap starts at the last frame that arrived: frames queued in the device or the OS when a
        # band is unplugged die with it (the unplug power-cycles it and its counters restart), so they
        # are inside the gap, not counted as lost.
        t_lost = min(time.time(), self.last_frame_t if self.last_frame_t is not None else time.time())
        self.connected = False
        while self.link.reopen(self._stop):
            self.decoder.clear()
            self.channel.pump = self.pump_once
            try:
                info, baseline = self._rehandshake()
                self.info = self.restore.apply(self.channel, self.info, info)
                if self.streaming_rate:
                    self.channel.request(MsgType.START, {"rate_hz": self.streaming_rate, "oversampling": 0})
            except (TeleFMGError, PortLost):
                continue  # it went away again, or is not answering yet
            finally:
                self.channel.pump = None
            self.assembler.reset()
            self.assembler.add_baseline(baseline)
            self.stats.reconnects += 1
            self.stats.gaps.append((t_lost, time.time()))
            self.connected = True
            return

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self.link.cancel_read()  # closing need not wait out the read timeout (50 ms an open)
            self._thread.join(timeout=2)
