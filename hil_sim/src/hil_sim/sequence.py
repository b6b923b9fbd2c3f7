"""Two motions one after the other: `first` until its end, then `second` from its own start, eased
from where `first` ended over BLEND_S (for `telefmg calibrate`'s prompts at the start of a donning,
then natural use in the same donning)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from telefmg.hand.minjerk import min_jerk_weight

from .hand_state import HandState, Motion

__all__ = ["Sequenced", "BLEND_S"]

BLEND_S = 1.0


class Sequenced:
    def __init__(self, first: Motion, second: Motion) -> None:
        self.first, self.second = first, second
        self.switch_s = first.duration_s
        shifted = [(a + self.switch_s, b + self.switch_s, name) for a, b, name in second.segments]
        self.segments = list(first.segments) + shifted

    @property
    def duration_s(self) -> float:
        return self.switch_s + self.second.duration_s

    def sample(self, t: ArrayLike) -> HandState:
        t = np.asarray(t, dtype=float)
        early = t < self.switch_s
        a, b = self.first.sample(t[early]), self.second.sample(t[~early] - self.switch_s)
        order = np.argsort(np.r_[np.flatnonzero(early), np.flatnonzero(~early)], kind="stable")

        def joined(x: np.ndarray, y: np.ndarray) -> np.ndarray:
            return np.concatenate([x, y])[order]

        angles, wrist = joined(a.angles, b.angles), joined(a.wrist, b.wrist)
        rotation, grip, acc = joined(a.rotation, b.rotation), joined(a.grip, b.grip), joined(_acc(a), _acc(b))
        s = np.clip((t - self.switch_s) / BLEND_S, 0.0, 1.0)
        w = np.where(t >= self.switch_s, min_jerk_weight(s), 1.0)[:, None]
        end = self.first.sample(np.array([self.switch_s]))  # ease from the first motion's last state
        angles = end.angles * (1 - w) + angles * w
        wrist = end.wrist * (1 - w) + wrist * w
        rotation = end.rotation[0] * (1 - w[:, 0]) + rotation * w[:, 0]
        grip = end.grip[0] * (1 - w[:, 0]) + grip * w[:, 0]
        return HandState(t, angles, wrist, rotation, grip, acc)

    def segment_at(self, t: float) -> str:
        return self.first.segment_at(t) if t < self.switch_s else self.second.segment_at(t - self.switch_s)


def _acc(s: HandState) -> np.ndarray:
    return np.zeros((len(s.t), 3)) if s.arm_acc is None else s.arm_acc
