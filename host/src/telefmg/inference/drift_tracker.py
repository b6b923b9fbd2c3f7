"""Tracking the band's slow drift after a donning's first minute without following the wearer.

Sweat, skin warming, FSR creep and the band sliding change each cell's level and gain over minutes;
the first minute's statistics go stale. A tracker that re-estimates them from whatever the band reads
follows the person instead: a fist held for two minutes looks like a drift (the failure of the tracker
tried with the glove-free calibration, research/calibration_drift.py). This one compares like with
like: it re-estimates a cell's mean and spread from the last WINDOW_S of frames only while the model's
own angles over that window are distributed as they were in the first minute (each joint's mean
within GATE_MEAN_SD of its first-minute spread, its spread within GATE_SPREAD_RATIO of it), that is
while the wearer does the same mix of movements. A held pose has no spread in its angles, a new task
another mix: the gate stays shut and the statistics stay. When open, the statistics move a share
BLOCK_S / TAU_S towards the window's each second (a time constant of TAU_S of matching activity)."""

from __future__ import annotations

import numpy as np

from .spread import spread_floor

__all__ = ["DriftTracker", "WINDOW_S", "TAU_S", "BLOCK_S"]

BLOCK_S = 1.0  # the statistics move at most once a second
WINDOW_S = 60.0  # the activity window compared with the first minute
TAU_S = 120.0  # the time constant of the re-estimation, in seconds of matching activity (twice the window)
GATE_MEAN_SD = 0.5
GATE_SPREAD_RATIO = 1.5


class DriftTracker:
    """Fed every frame (model units) and the angles the model gave for it; `update` says whether the
    standardisation (mean, std) should now be the tracker's."""

    def __init__(self, rate_hz: float, mean: np.ndarray, std: np.ndarray, ref_angles: np.ndarray) -> None:
        """mean, std: the first minute's statistics; ref_angles (frames, joints): the model's angles
        over the settled part of that minute."""
        self.block = max(1, int(round(BLOCK_S * rate_hz)))
        self.blocks = max(2, int(round(WINDOW_S / BLOCK_S)))
        self.rate = BLOCK_S / TAU_S
        self.mean, self.std = mean.astype(np.float64), std.astype(np.float64)
        self.ref_mean = ref_angles.mean(0)
        self.ref_std = np.maximum(ref_angles.std(0), 1e-3)
        cells, joints = len(mean), ref_angles.shape[1]
        # per second: sums of u, u^2, angles, angles^2, in a ring of the last `blocks` seconds
        self._ring = np.zeros((self.blocks, 2 * cells + 2 * joints))
        self._acc = np.zeros(2 * cells + 2 * joints)
        self._n, self._filled, self.updates, self.gate_open = 0, 0, 0, False
        self.cells = cells

    def observe(self, u: np.ndarray, angles: np.ndarray) -> bool:
        """True when this frame ended a second in which the statistics moved."""
        self._acc += np.concatenate([u, u * u, angles, angles * angles])
        self._n += 1
        if self._n < self.block:
            return False
        self._ring[self._filled % self.blocks] = self._acc
        self._filled += 1
        self._acc[:] = 0
        self._n = 0
        if self._filled < self.blocks:
            return False
        total = self._ring.sum(0) / (self.blocks * self.block)
        c = self.cells
        u_mean, u_sq, a_mean, a_sq = (
            total[:c],
            total[c : 2 * c],
            total[2 * c : -len(self.ref_mean)],
            total[-len(self.ref_mean) :],
        )
        a_std = np.sqrt(np.maximum(a_sq - a_mean * a_mean, 0.0))
        ratio = a_std / self.ref_std
        self.gate_open = bool(
            (np.abs(a_mean - self.ref_mean) <= GATE_MEAN_SD * self.ref_std).all()
            and (ratio <= GATE_SPREAD_RATIO).all()
            and (ratio >= 1 / GATE_SPREAD_RATIO).all()
        )
        if not self.gate_open:
            return False
        u_std = spread_floor(np.sqrt(np.maximum(u_sq - u_mean * u_mean, 0.0)))
        self.mean += self.rate * (u_mean - self.mean)
        self.std *= (u_std / self.std) ** self.rate
        self.updates += 1
        return True
