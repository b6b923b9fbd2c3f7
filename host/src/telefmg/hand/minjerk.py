"""Minimum-jerk motion between keyframes: how the emulator's keyframed scenarios move and how
`telefmg calibrate` labels the moves between its prompts."""

from __future__ import annotations

from typing import cast

import numpy as np

__all__ = ["min_jerk_weight", "min_jerk_path"]


def min_jerk_weight(s: np.ndarray) -> np.ndarray:
    """The share of a move done at phase s in [0, 1]: 10 s^3 - 15 s^4 + 6 s^5."""
    return cast(np.ndarray, 10 * s**3 - 15 * s**4 + 6 * s**5)


def min_jerk_path(times: np.ndarray, values: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(K,) key times and (K, D) key values -> (T, D) at times t; held at the ends."""
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    s = np.clip((t - times[i]) / np.maximum(times[i + 1] - times[i], 1e-9), 0.0, 1.0)
    w = min_jerk_weight(s)[:, None]
    return cast(np.ndarray, values[i] * (1 - w) + values[i + 1] * w)
