"""Frames as numpy arrays, and the bounded ring buffer the reader fills."""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from telefmg.protocol.wire import BAND_GRID

__all__ = ["Frames", "FrameRing", "FIELDS"]

FIELDS = ("seq", "t_device_us", "t_host", "t_arrival", "flags", "baseline_id", "raw", "calibrated")


@dataclass
class Frames:
    """N frames. raw counts (N, C); calibrated = raw - baseline (N, C) float32."""

    seq: np.ndarray
    t_device_us: np.ndarray
    t_host: np.ndarray  # de-jittered host time (s, time.time() clock)
    t_arrival: np.ndarray  # when the bytes were read (s)
    flags: np.ndarray
    baseline_id: np.ndarray
    raw: np.ndarray
    calibrated: np.ndarray
    grid_shape: tuple[int, int] = (4, 7)

    def __len__(self) -> int:
        return len(self.seq)

    @property
    def grid(self) -> np.ndarray:
        """Calibrated values as (N, rows, cols), row-major in the board's sensor order."""
        return self.calibrated.reshape(len(self), *self.grid_shape)

    @classmethod
    def concat(cls, parts: list[Frames], n_channels: int, grid_shape: tuple[int, int] = BAND_GRID) -> Frames:
        if not parts:
            return cls.empty(n_channels, grid_shape)
        return cls.of({f: np.concatenate([getattr(p, f) for p in parts]) for f in FIELDS}, grid_shape)

    @classmethod
    def of(cls, arrays: dict[str, np.ndarray], grid_shape: tuple[int, int] = (4, 7)) -> Frames:
        """From one array per name in FIELDS."""
        return cls(**{f: arrays[f] for f in FIELDS}, grid_shape=grid_shape)

    @classmethod
    def empty(cls, n: int, grid_shape: tuple[int, int] = BAND_GRID) -> Frames:
        return cls(
            np.zeros(0, np.int64),
            np.zeros(0, np.int64),
            np.zeros(0),
            np.zeros(0),
            np.zeros(0, np.uint8),
            np.zeros(0, np.uint16),
            np.zeros((0, n), np.uint16),
            np.zeros((0, n), np.float32),
            grid_shape,
        )

    def row(self, i: int) -> dict[str, Any]:
        return {
            "seq": int(self.seq[i]),
            "t_device_us": int(self.t_device_us[i]),
            "t_host": float(self.t_host[i]),
            "flags": int(self.flags[i]),
            "baseline_id": int(self.baseline_id[i]),
            "raw": self.raw[i].tolist(),
            "calibrated": [float(x) for x in self.calibrated[i]],
        }


class FrameRing:
    """Fixed-capacity FIFO of frames; when full the oldest are overwritten and counted."""

    def __init__(self, capacity: int, n_channels: int, grid_shape: tuple[int, int] = BAND_GRID) -> None:
        self.capacity, self.grid_shape = capacity, grid_shape
        e = Frames.empty(n_channels)
        self._arrays = {f: np.zeros((capacity,) + getattr(e, f).shape[1:], getattr(e, f).dtype) for f in FIELDS}
        self._head = 0  # next write
        self._count = 0
        self.overwritten = 0
        self.cond = threading.Condition()

    def __len__(self) -> int:
        return self._count

    def push(self, f: Frames) -> None:
        n = len(f)
        if n == 0:
            return
        with self.cond:
            if n > self.capacity:
                f = Frames.of({k: getattr(f, k)[-self.capacity :] for k in FIELDS}, self.grid_shape)
                self.overwritten += n - self.capacity
                n = self.capacity
            if self._head + n <= self.capacity:  # the usual case: one contiguous slice
                sl = slice(self._head, self._head + n)
                for k in FIELDS:
                    self._arrays[k][sl] = getattr(f, k)
            else:
                idx = (self._head + np.arange(n)) % self.capacity
                for k in FIELDS:
                    self._arrays[k][idx] = getattr(f, k)
            self._head = (self._head + n) % self.capacity
            over = max(0, self._count + n - self.capacity)
            self.overwritten += over
            self._count = min(self._count + n, self.capacity)
            self.cond.notify_all()

    def pop(self, n: int) -> Frames:
        with self.cond:
            n = min(n, self._count)
            start = (self._head - self._count) % self.capacity
            if start + n <= self.capacity:
                sl = slice(start, start + n)
                out = Frames.of({k: self._arrays[k][sl].copy() for k in FIELDS}, self.grid_shape)
            else:
                idx = (start + np.arange(n)) % self.capacity
                out = Frames.of({k: self._arrays[k][idx].copy() for k in FIELDS}, self.grid_shape)
            self._count -= n
            return out
