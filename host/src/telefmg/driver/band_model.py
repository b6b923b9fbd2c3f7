"""The band's own model: uploading a blob (MODEL_BEGIN, MODEL_CHUNK, MODEL_COMMIT), and the ANGLES
stream it sends instead of (or with) DATA (protocol/PROTOCOL.md)."""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import MAX_MODEL_CHUNK, Message, MsgType, NakCode

from .channel import CommandChannel
from .naks import nak_error

__all__ = ["AngleFrames", "AngleStream", "upload_blob", "CHUNK_RETRIES", "WINDOW"]

CHUNK_RETRIES = 3  # windows in a row that move nothing before the upload gives up
WINDOW = 32  # chunks in flight: 7.7 kB, well inside a USB or UART receive buffer


@dataclass
class AngleFrames:
    seq: np.ndarray  # (n,) uint32
    t_device_us: np.ndarray  # (n,) uint32, the band's clock when the frame's scan began
    t_host: np.ndarray  # (n,) float64, arrival (time.time())
    model_id: np.ndarray  # (n,) uint32
    angles: np.ndarray  # (n, outputs) float32 degrees

    def __len__(self) -> int:
        return len(self.seq)


class AngleStream:
    """ANGLES messages as they arrive: a bounded buffer read in order, the sequence gaps counted."""

    def __init__(self, capacity: int = 100_000) -> None:
        self._buf: deque[tuple[int, int, float, int, list[int]]] = deque(maxlen=capacity)
        self.cond = threading.Condition()
        self.frames = 0
        self.lost = 0  # frames the sequence numbers say never arrived
        self._last_seq: int | None = None

    def push(self, m: Message, t_host: float) -> None:
        seq = m["seq"]
        if self._last_seq is not None and seq > self._last_seq + 1:
            self.lost += seq - self._last_seq - 1
        self._last_seq = seq
        self.frames += 1
        with self.cond:
            self._buf.append((seq, m["t_us"], t_host, m["model_id"], m["centideg"]))
            self.cond.notify_all()

    def read(self, n: int, timeout: float | None, failed: Callable[[], None]) -> AngleFrames:
        deadline = None if timeout is None else time.monotonic() + timeout
        with self.cond:
            while len(self._buf) < n:
                failed()
                left = None if deadline is None else deadline - time.monotonic()
                if left is not None and left <= 0:
                    break
                self.cond.wait(0.1 if left is None else min(left, 0.1))
            rows = [self._buf.popleft() for _ in range(min(n, len(self._buf)))]
        return self._pack(rows)

    @staticmethod
    def _pack(rows: list[tuple[Any, ...]]) -> AngleFrames:
        if not rows:
            z = np.zeros(0, np.uint32)
            return AngleFrames(z, z, np.zeros(0), z, np.zeros((0, 0), np.float32))
        seq, t_us, t_host, ids, cd = zip(*rows)
        return AngleFrames(
            np.array(seq, np.uint32),
            np.array(t_us, np.uint32),
            np.array(t_host),
            np.array(ids, np.uint32),
            np.array(cd, np.float32) / 100.0,
        )


def upload_blob(channel: CommandChannel, blob: bytes, progress: Callable[[int, int], None] | None = None) -> int:
    """Sends a model blob and commits it; returns the model id the band acknowledged. A refusal raises
    TeleFMGError naming the reason (too large, damaged, wrong grid or rate); the band keeps streaming
    throughout and keeps its model in flash, if it has one.

    Chunks go WINDOW at a time (go-back-N): the band takes them only in order, so after a chunk lost or
    damaged on the line every later one is refused with the count it holds, and the host resends from there."""
    channel.request(MsgType.MODEL_BEGIN, {"total_bytes": len(blob)})
    confirmed, stalls = 0, 0
    while confirmed < len(blob):
        with channel.exclusive():
            sent, at = 0, confirmed
            while sent < WINDOW and at < len(blob):
                piece = blob[at : at + MAX_MODEL_CHUNK]
                channel.send(MsgType.MODEL_CHUNK, {"offset": at, "data": piece})
                at += len(piece)
                sent += 1
            before = confirmed
            for _ in range(sent):
                try:
                    m = channel.wait(_chunk_reply, channel.timeout)
                except TeleFMGError:
                    break  # replies lost: resend from what the band last confirmed
                if m.type == MsgType.ACK:
                    confirmed = max(confirmed, m["value"])
                elif m["cmd_type"] == MsgType.MODEL_CHUNK and m["code"] == NakCode.OUT_OF_RANGE:
                    confirmed = m["detail"]  # out of step: the band says how much it holds
                elif m["cmd_type"] == MsgType.MODEL_CHUNK:
                    raise nak_error(MsgType.MODEL_CHUNK, m)
        stalls = stalls + 1 if confirmed == before else 0
        if stalls > CHUNK_RETRIES:
            raise TeleFMGError(
                ErrorCode.TIMEOUT, f"the upload stalled at byte {confirmed} of {len(blob)}: is the link working?"
            )
        if progress:
            progress(confirmed, len(blob))
    return int(channel.request(MsgType.MODEL_COMMIT, timeout=max(channel.timeout, 3.0))["value"])


def _chunk_reply(m: Message) -> bool:
    """A chunk's ACK or NAK, or the NAK of a frame the band could not read (cmd 0: a chunk damaged on the line)."""
    return m.type in (MsgType.ACK, MsgType.NAK) and m["cmd_type"] in (MsgType.MODEL_CHUNK, 0)
