"""Device microseconds -> host seconds, with offset and drift estimated online (as LSL does).

Arrival times are device times plus a positive, jittery latency, so the fit is a line through the
lower envelope of (device, host) pairs: least-squares slope, intercept at the minimum residual.
"""

from __future__ import annotations

from typing import cast

import numpy as np

__all__ = ["Unwrapper", "ClockSync"]


class Unwrapper:
    """32-bit counter -> monotonic int64 (device timestamps wrap every 71.6 minutes)."""

    def __init__(self, bits: int = 32) -> None:
        self._mod = 1 << bits
        self._base = 0
        self._last: int | None = None

    def __call__(self, values: np.ndarray) -> np.ndarray:
        v = values.astype(np.int64)
        if len(v) == 0:
            return v
        prev = np.concatenate([[v[0] if self._last is None else self._last], v[:-1]])
        wraps = np.cumsum(v - prev < -self._mod // 2)
        out = v + (self._base + wraps * self._mod)
        self._base += int(wraps[-1]) * self._mod
        self._last = int(v[-1])
        return cast(np.ndarray, out)

    def reset(self) -> None:
        self._base, self._last = 0, None


class ClockSync:
    def __init__(self, window_s: float = 30.0, max_points: int = 512, refit_s: float = 0.25) -> None:
        self.window_s, self.max_points, self.refit_s = window_s, max_points, refit_s
        self._dev = np.zeros(0)
        self._host = np.zeros(0)
        self._pending: list[tuple[float, float]] = []
        self._last_fit = -np.inf
        self.slope = 1.0
        self.intercept: float | None = None

    def update(self, dev_s: np.ndarray, host_s: np.ndarray) -> None:
        """Adds pairs; refits at most every refit_s of device time (cheap on a hot path)."""
        if len(dev_s) == 0:
            return
        self._pending.append((float(dev_s[-1]), float(host_s[-1])))
        if len(dev_s) > 1:
            self._pending.append((float(dev_s[0]), float(host_s[0])))
        if self.intercept is not None and dev_s[-1] - self._last_fit < self.refit_s:
            # between refits only the envelope moves: a frame that came earlier than the line
            self.intercept = min(self.intercept, float(np.min(host_s - self.slope * dev_s)))
            return
        self._last_fit = float(dev_s[-1])
        pts = np.array(self._pending)
        self._pending.clear()
        order = np.argsort(pts[:, 0])
        self._dev = np.concatenate([self._dev, pts[order, 0]])
        self._host = np.concatenate([self._host, pts[order, 1]])
        keep = self._dev > self._dev[-1] - self.window_s
        self._dev, self._host = self._dev[keep][-self.max_points :], self._host[keep][-self.max_points :]
        if len(self._dev) >= 8 and self._dev[-1] - self._dev[0] > 1.0:
            d = self._dev - self._dev.mean()
            slope = float((d * (self._host - self._host.mean())).sum() / (d * d).sum())
            self.slope = slope if abs(slope - 1) < 1e-3 else 1.0  # a crystal drifts by ppm, never more
        self.intercept = float(np.min(self._host - self.slope * self._dev))

    def to_host(self, dev_s: np.ndarray) -> np.ndarray:
        if self.intercept is None:
            return np.full(len(dev_s), np.nan)
        return cast(np.ndarray, self.intercept + self.slope * dev_s)

    def reset(self) -> None:
        self.__init__(self.window_s, self.max_points, self.refit_s)  # type: ignore[misc]
