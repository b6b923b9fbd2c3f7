"""Fault injection on a device-to-host byte stream, frame by frame, with a log of what was done.

Spec string (comma separated, any subset):
  loss=P        percent of frames that lose one byte        flip=P     percent of frames with one bit flipped
  garbage=P     percent of frame gaps that get a junk burst stall=MS@S  stop the link MS ms every S s
  disconnect=AT:FOR  port vanishes at AT s for FOR s (device reboots, as on a USB unplug)
  noread=AT:FOR      device-side view of a host that stops reading at AT s for FOR s
  stall, disconnect and noread may each be given several times (several unplugs in one run)
  throttle=bt   Bluetooth serial at 115200 baud 8N1 (11,520 B/s); the device reports that link
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import MsgType
from telefmg.protocol.framing import FrameStatus, classify

__all__ = ["FaultConfig", "FaultInjector", "FaultLog", "WholeBlocks", "BT_BYTES_PER_S"]


def _number(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise ValueError(text)
    return value


BT_BYTES_PER_S = 11520


@dataclass
class FaultConfig:
    loss_pct: float = 0.0
    flip_pct: float = 0.0
    garbage_pct: float = 0.0
    stalls: list[tuple[float, float]] = field(default_factory=list)  # (ms, every s), each on its own
    disconnects: list[tuple[float, float]] = field(default_factory=list)  # (at s, for s), in time order
    noreads: list[tuple[float, float]] = field(default_factory=list)  # (at s, for s)
    throttle_bt: bool = False

    @classmethod
    def parse(cls, spec: str | None) -> FaultConfig:
        """Any subset of the kinds; stall=, disconnect= and noread= may each be given several times."""
        cfg = cls()
        for item in (spec or "").replace(";", ",").split(","):
            if item.strip():
                cfg._add(item.strip())
        cfg.disconnects.sort()
        overlap = [b for a, b in zip(cfg.disconnects, cfg.disconnects[1:]) if b[0] < a[0] + a[1]]
        if overlap:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"disconnect at {overlap[0][0]:g} s starts while the "
                "device is still unplugged; space the unplugs apart",
            )
        return cfg

    def _add(self, item: str) -> None:
        key, _, value = item.partition("=")
        try:
            if key in ("loss", "flip", "garbage"):
                pct = _number(value)
                if not 0 <= pct <= 100:
                    raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"{key}={value}: a percentage 0..100")
                setattr(self, f"{key}_pct", pct)
            elif key == "stall":
                ms, _, every = value.partition("@")
                pair = (_number(ms), _number(every or "5"))
                if pair[0] <= 0 or pair[1] <= 0 or pair[0] / 1000 >= pair[1]:
                    raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"stall={value}: MS > 0 and shorter than every S > 0")
                self.stalls.append(pair)
            elif key in ("disconnect", "noread"):
                at, _, dur = value.partition(":")
                pair = (_number(at), _number(dur or "1"))
                if pair[0] < 0 or pair[1] <= 0:
                    raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"{key}={value}: AT >= 0 s and FOR > 0 s")
                (self.disconnects if key == "disconnect" else self.noreads).append(pair)
            elif key == "throttle" and value in ("bt", "bluetooth"):
                self.throttle_bt = True
            else:
                raise ValueError(key)
        except ValueError:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"bad fault {item!r}; use loss=P,flip=P,garbage=P,"
                "stall=MS@S,disconnect=AT:FOR,noread=AT:FOR,throttle=bt",
            ) from None

    @property
    def corrupts(self) -> bool:
        return self.loss_pct > 0 or self.flip_pct > 0 or self.garbage_pct > 0


@dataclass
class FaultLog:
    """What the injector did; tests compare it with what the host counted."""

    data_frames_damaged: int = 0
    other_frames_damaged: int = 0
    bytes_lost: int = 0
    bits_flipped: int = 0
    garbage_bursts: int = 0
    stalls: int = 0
    disconnects: int = 0
    noread_periods: int = 0
    damaged_seqs: list[int] = field(default_factory=list)
    events: list[tuple[float, str]] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {k: v for k, v in self.__dict__.items() if k not in ("events", "damaged_seqs")}


class WholeBlocks:
    """A device's byte stream cut at its frame delimiters: the encoded blocks that are complete (empty
    ones too, so every delimiter is kept), the rest waiting for its delimiter."""

    def __init__(self) -> None:
        self._partial = bytearray()

    def feed(self, data: bytes) -> list[bytes]:
        self._partial += data
        end = self._partial.rfind(0)
        if end < 0:
            return []
        chunk, self._partial = bytes(self._partial[: end + 1]), self._partial[end + 1 :]
        return chunk.split(b"\x00")[:-1]


class FaultInjector:
    def __init__(self, cfg: FaultConfig, seed: int = 0) -> None:
        self.cfg, self.log = cfg, FaultLog()
        self._rng = np.random.default_rng(seed + 104729)
        self._blocks = WholeBlocks()

    def process(self, data: bytes, t_s: float) -> bytes:
        """Damages whole frames of data (kept on frame boundaries) as configured."""
        if not self.cfg.corrupts:
            return data
        out = bytearray()
        for block in self._blocks.feed(data):
            out += self._damage(bytearray(block), t_s)
            out.append(0)
        return bytes(out)

    def _damage(self, block: bytearray, t_s: float) -> bytes:
        cfg, rng, log = self.cfg, self._rng, self.log
        prefix = b""
        if cfg.garbage_pct and rng.random() * 100 < cfg.garbage_pct:
            burst = bytes(rng.integers(1, 256, int(rng.integers(1, 33)), dtype=np.uint8))
            prefix = burst + b"\x00"  # junk ends at a delimiter: one bad frame, no DATA lost
            log.garbage_bursts += 1
            log.events.append((t_s, "garbage"))
        original = bytes(block)
        hit = False
        if block and cfg.loss_pct and rng.random() * 100 < cfg.loss_pct:
            del block[int(rng.integers(len(block)))]
            log.bytes_lost += 1
            hit = True
        if block and cfg.flip_pct and rng.random() * 100 < cfg.flip_pct:
            i = int(rng.integers(len(block)))
            for bit in rng.permutation(8):
                if block[i] ^ (1 << int(bit)):  # never make a delimiter: that would split the frame
                    block[i] ^= 1 << int(bit)
                    break
            log.bits_flipped += 1
            hit = True
        if hit:
            self._count_damaged(original, t_s)
        return prefix + bytes(block)

    def _count_damaged(self, original: bytes, t_s: float) -> None:
        status, payload = classify(original)
        if status is FrameStatus.FRAME and payload[0] == MsgType.DATA:
            self.log.data_frames_damaged += 1
            self.log.damaged_seqs.append(int.from_bytes(payload[1:5], "little"))
        else:
            self.log.other_frames_damaged += 1
        self.log.events.append((t_s, "damage"))
