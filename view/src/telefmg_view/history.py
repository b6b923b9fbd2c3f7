"""What the page plots over time, kept in the view process: the link's health a second a point over
the last 5 minutes, and how the prediction tracks the glove over the last 10 s (mean absolute error
per joint; the pose lag, how far the prediction runs behind the glove)."""

from __future__ import annotations

import threading
from collections import deque

import numpy as np

__all__ = ["LinkHistory", "tracking", "strip_picks", "strip_tracking", "LINK_HISTORY_S", "MAX_LAG_S"]

LINK_HISTORY_S = 300  # one point a second
MAX_LAG_S = 0.5  # the longest pose lag looked for
MIN_GLOVE_MOTION_DEG = 3.0  # below this spread the glove held still: no lag to time


class LinkHistory:
    """One point a second: measured rate and the frames lost, dropped and reconnects in that second.
    `sample` is called often (each display tick); it keeps a point once a second has passed, so a link
    that went quiet still gets its points (a rate of 0)."""

    def __init__(self) -> None:
        self.lock = threading.Lock()
        self.points: deque = deque(maxlen=LINK_HISTORY_S)  # (index, t, rate, lost, dropped, reconnects)
        self._n = 0
        self._t_last: float | None = None
        self._totals: tuple[int, int, int] | None = None

    def sample(self, now: float, rate: float, lost: int, dropped: int, reconnects: int) -> None:
        if self._t_last is not None and now - self._t_last < 1.0:
            return
        totals = (lost, dropped, reconnects)
        before = self._totals or totals
        # a counter that went back (the driver's stats reset) counts as nothing new, not a negative
        delta = [max(0, a - b) for a, b in zip(totals, before)]
        with self.lock:
            self.points.append((self._n, now, round(rate, 1), *delta))
            self._n += 1
        self._t_last, self._totals = now, totals

    def after(self, index: int) -> dict:
        """The points after `index` (a page keeps those it has), column by column."""
        with self.lock:
            got = [p for p in self.points if p[0] > index]
        cols: list = list(zip(*got)) if got else [[]] * 6
        return {
            "last": got[-1][0] if got else index,
            "t": list(cols[1]),
            "rate": list(cols[2]),
            "lost": list(cols[3]),
            "dropped": list(cols[4]),
            "reconnects": list(cols[5]),
        }


def tracking(t: np.ndarray, predicted: np.ndarray, glove: np.ndarray) -> dict:
    """Over (n,) times and (n, 10) angles at a steady rate: each joint's mean absolute error, and the
    pose lag in ms (the shift of the glove, within +-MAX_LAG_S, that best matches the prediction,
    refined between samples; negative when the prediction runs ahead), None when the glove barely moved
    (nothing to time) or there are too few points."""
    ok = np.isfinite(predicted).all(1) & np.isfinite(glove).all(1)
    t, predicted, glove = t[ok], predicted[ok], glove[ok]
    if len(t) < 10:
        return {"mae": None, "lag_ms": None}
    mae = np.abs(predicted - glove).mean(0)
    dt = float(np.median(np.diff(t)))
    max_shift = int(MAX_LAG_S / dt) if dt > 0 else 0
    moving = np.ptp(glove, 0) >= MIN_GLOVE_MOTION_DEG
    lag = None
    if moving.any() and 2 < max_shift < len(t) // 2:
        p, g = predicted[:, moving], glove[:, moving]
        n, shifts = len(p), np.arange(-max_shift, max_shift + 1)
        # the prediction at i against the glove at i - s (s > 0: the prediction behind): squared error per shift
        err = np.array([np.mean((p[s:] - g[: n - s]) ** 2 if s >= 0 else (p[: n + s] - g[-s:]) ** 2) for s in shifts])
        k = int(np.argmin(err))
        shift = float(shifts[k])
        if 0 < k < len(err) - 1:  # a parabola through the three around the minimum: below one sample
            a, b, c = err[k - 1], err[k], err[k + 1]
            curve = a - 2 * b + c
            shift += 0.5 * (a - c) / curve if curve > 0 else 0.0
        lag = round(shift * dt * 1000.0, 1)
    window = [float(t[0]), float(t[-1])]  # which points it was made from: the page plots the same
    return {"mae": [round(float(x), 2) for x in mae], "lag_ms": lag, "window": window}


def strip_tracking(points: list[tuple], span_s: float) -> dict:
    """`tracking` over the last span_s of (t, predicted, glove) points, those with both sets of angles."""
    newest = points[-1][0] if points else 0.0
    both = [p for p in points if p[1] is not None and p[2] is not None and p[0] >= newest - span_s]
    if not both:
        return {"mae": None, "lag_ms": None}
    t, predicted, glove = (np.array(c, dtype=float) for c in zip(*both))
    return tracking(t, predicted, glove)


def strip_picks(t_host, last_t: float, hz: float) -> tuple[set[int], float]:
    """Which frames of a batch (by their host times) become points of the 10 s plots, one each 1/hz at
    most whatever the stream rate, and the time of the newest; a clock that went back starts afresh."""
    picks = set()
    for i, t in enumerate(t_host.tolist()):
        if t - last_t >= 1.0 / hz or t < last_t - 1.0:
            picks.add(i)
            last_t = t
    return picks, last_t
