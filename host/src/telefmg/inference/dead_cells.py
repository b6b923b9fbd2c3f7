"""Cells a model should not trust (a self-test's verdict, or the user's word): each reads as its
relaxed baseline, calibrated 0, which the models take as a sensor that does not move (a dead cell)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .runner_api import Runner

__all__ = ["DeadCells", "unwrapped"]


class DeadCells:
    def __init__(self, runner: Runner, cells: Sequence[int]) -> None:
        self.inner, self.cells = runner, np.asarray(sorted(set(cells)), int)
        self.meta: dict[str, Any] = runner.meta

    @property
    def warming_up(self) -> bool:
        return self.inner.warming_up

    def reset(self) -> None:
        self.inner.reset()

    def step(self, frame: np.ndarray) -> np.ndarray:
        f = np.array(frame, dtype=np.float32, copy=True)
        f.reshape(-1)[self.cells] = 0.0
        return self.inner.step(f)


def unwrapped(runner: Runner) -> Runner:
    """The model runner inside a DeadCells (a donning adapter says its state through it)."""
    return runner.inner if isinstance(runner, DeadCells) else runner
