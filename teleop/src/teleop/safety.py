"""Safety between predictions and the robot: stale-data hold then ease to open, joint velocity limits,
clamping to joint limits."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .retarget import HandConfig

__all__ = ["SafetyConfig", "SafetyFilter"]


@dataclass
class SafetyConfig:
    stale_s: float = 0.15  # no frame for this long: hold the last pose
    ease_after_s: float = 0.5  # still nothing: ease to the open pose
    ease_s: float = 1.5  # over this long
    max_velocity_rad_s: float = 8.0


class SafetyFilter:
    """update(t, target or None) -> the command to send. None means no fresh prediction this tick."""

    def __init__(self, hand: HandConfig, cfg: SafetyConfig | None = None) -> None:
        self.hand, self.cfg = hand, cfg or SafetyConfig()
        self.open = hand.open_pose()
        self.q = self.open.copy()
        self._t: float | None = None
        self._last_fresh: float | None = None
        self._ease_from: tuple[np.ndarray, float] | None = None
        self.state = "init"

    def update(self, t: float, target: np.ndarray | None) -> np.ndarray:
        cfg = self.cfg
        dt = 0.0 if self._t is None else max(t - self._t, 0.0)
        self._t = t
        if target is not None:
            self._last_fresh = t
            goal = self.hand.clamp(target)
            self.state = "live"
            self._ease_from = None
        else:
            age = math.inf if self._last_fresh is None else t - self._last_fresh
            if age < cfg.stale_s:
                goal = self.q
            elif age < cfg.ease_after_s:
                goal, self.state = self.q, "hold"
            else:
                if self._ease_from is None:  # the ease runs on the clock of the data loss itself
                    start = t if self._last_fresh is None else self._last_fresh + cfg.ease_after_s
                    self._ease_from = (self.q.copy(), start)
                q0, t0 = self._ease_from
                s = min((t - t0) / cfg.ease_s, 1.0)
                s = s * s * (3 - 2 * s)
                goal, self.state = q0 + (self.open - q0) * s, "easing" if s < 1 else "open"
        step = cfg.max_velocity_rad_s * dt
        if self.state == "init" or dt == 0.0:
            self.q = self.hand.clamp(goal)
        else:
            self.q = self.hand.clamp(self.q + np.clip(goal - self.q, -step, step))
        return self.q.copy()
