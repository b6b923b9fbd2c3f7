"""Synthetic donnings for the adaptation tests: one hand signal read through each donning's own
per-cell gain and offset, so what a donning changes is known exactly."""

import numpy as np

from model_export.data import Session

RATE = 40.0


def synthetic_donning(seed: int, frames: int = 4000, dead: int | None = None) -> Session:
    """One donning: the same hand signal read through this donning's own per-cell gain and offset."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames) / RATE
    y = np.stack([30 + 25 * np.sin(2 * np.pi * (0.2 + 0.03 * j) * t + j) for j in range(10)], 1)
    mix = np.random.default_rng(99).normal(0, 1, (10, 28))  # how the hand presses the cells: fixed
    pressure = 400 + (y - 30) @ mix * 4
    gain, offset = rng.uniform(0.5, 1.6, 28), rng.normal(0, 150, 28)
    x = pressure * gain + offset + rng.normal(0, 3, pressure.shape)
    if dead is not None:
        x[:, dead] = 0.0
    return Session(f"d{seed}", "u", x.reshape(frames, 4, 7).astype(np.float32), y.astype(np.float32), RATE)
