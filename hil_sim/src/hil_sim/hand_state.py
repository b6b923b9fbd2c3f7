"""The virtual hand's state over time: what the forearm and the glove are driven by."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["HandState", "Motion"]


@dataclass
class HandState:
    t: np.ndarray  # (T,) s
    angles: np.ndarray  # (T, 10) deg
    wrist: np.ndarray  # (T, 2) flexion, deviation, deg
    rotation: np.ndarray  # (T,) deg
    grip: np.ndarray  # (T,) 0..1
    arm_acc: np.ndarray | None = None  # (T, 3) m/s^2, world frame (x along the forearm, z up); None: still
    press_n: np.ndarray | None = None  # (T, 28) N pressed onto the sensors from outside (the other hand)

    def __len__(self) -> int:
        return len(self.t)


class Motion(Protocol):
    """What the devices are driven by: keyframed scenarios and natural motion alike."""

    segments: list[tuple[float, float, str]]

    @property
    def duration_s(self) -> float: ...

    def sample(self, t: ArrayLike) -> HandState: ...

    def segment_at(self, t: float) -> str: ...
