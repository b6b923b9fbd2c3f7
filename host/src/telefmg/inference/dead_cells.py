"""Cells a model should not trust (a self-test's verdict, or the user's word): each reads as its
relaxed baseline, calibrated 0, which the models take as a sensor that does not move (a dead cell)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .runner_api import Runner

__all__ = ["DeadCells", "parse_dead_cells", "unwrapped"]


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


def parse_dead_cells(text: str, port: str, n: int = 28) -> list[int]:
    """'3,17' -> [3, 17]; 'selftest' -> the cells the last self-test of `port` distrusted."""
    if text.strip() == "selftest":
        from telefmg.selftest.store import last_result

        last = last_result(port)
        if last is None:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"--dead-cells selftest: no self-test of {port} yet; run telefmg selftest --port {port}",
            )
        return [int(c) for c in last.get("distrusted_cells", [])]
    try:
        cells = [int(c) for c in text.split(",") if c.strip()]
    except ValueError:
        cells = [-1]
    if any(not 0 <= c < n for c in cells):
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"--dead-cells {text!r}: give channels 0..{n - 1} separated by commas, or 'selftest'",
        )
    return cells
