"""The `selftest` scenario: a person who follows `telefmg selftest`'s prompts as they appear.

Relaxed until the band starts streaming (the passive part runs then); from the first streamed scan,
telefmg.selftest.timeline's steps: relax, fist, open wide, relax, then each lit cell pressed with a
fingertip of the other hand (4 to 8 N on the cell, a tenth of it on the cells beside it on the same
strap, 40 ms of jitter in when each press lands), then relaxed to the end.
"""

from __future__ import annotations

from functools import partial

import numpy as np
from numpy.typing import ArrayLike

from telefmg.hand.poses import FIST, REST_POSE
from telefmg.selftest.timeline import POSE_HOLD_S, POSE_MOVE_S, PRESS_WINDOW, guided_steps

from .hand_state import HandState
from .scenarios import Scenario, _Builder

__all__ = ["SelftestPerson"]

PRESS_N = (4.0, 8.0)
NEIGHBOUR_SHARE = 0.1
PRESS_RAMP_S = 0.12
ROWS, COLS = 4, 7


class SelftestPerson:
    def __init__(self, minutes: float, seed: int) -> None:
        self.total_s = minutes * 60.0
        self.started_at: float | None = None
        rng = np.random.default_rng([seed, 440])
        b = _Builder(rng, arm_motion=False)
        steps = guided_steps(press=True)
        for s in steps:
            d = s.end_s - s.start_s
            if s.kind == "fist":
                b.segment("fist", partial(b.hold, FIST, 0.5, POSE_MOVE_S, POSE_HOLD_S, calm=True))
            elif s.kind == "open":
                b.segment("open", partial(b.hold, np.zeros(10), 0.0, POSE_MOVE_S, POSE_HOLD_S, calm=True))
            elif s.kind == "relax" and s.start_s > 0:  # back from the open hand
                b.segment("relax", partial(b.hold, REST_POSE, 0.0, d * 0.6, d * 0.4, calm=True))
            elif s.kind == "relax":
                b.segment("relax", partial(b.hold, REST_POSE, 0.0, 0.1, d - 0.1, calm=True))
        b.segment(
            "presses", lambda: b.hold(REST_POSE, 0.0, 0.1, max(steps[-1].end_s - b.times[-1] - 0.1, 0.1), calm=True)
        )
        self._poses: Scenario = b.build()
        presses = [s for s in steps if s.kind == "press"]
        self._press_cell = np.array([s.cell for s in presses], int)
        self._press_at = np.array([s.start_s for s in presses]) + rng.normal(0, 0.04, len(presses))
        self._press_n = rng.uniform(*PRESS_N, len(presses))
        self._press_len = PRESS_WINDOW[1] + 0.04
        self.segments = [(0.0, self.total_s, "selftest")]

    @property
    def duration_s(self) -> float:
        return self.total_s

    def begin(self, t_s: float) -> None:
        """The band started streaming at t_s: the prompts start now."""
        if self.started_at is None:
            self.started_at = t_s

    def segment_at(self, t: float) -> str:
        if self.started_at is None or t < self.started_at:
            return "waiting"
        return self._poses.segment_at(t - self.started_at)

    def sample(self, t: ArrayLike) -> HandState:
        t = np.asarray(t, dtype=float)
        rel = t - self.started_at if self.started_at is not None else np.full_like(t, -1.0)
        h = self._poses.sample(np.maximum(rel, 0.0))
        h.t = t
        press = np.zeros((len(t), ROWS * COLS))
        for cell, at, force in zip(self._press_cell, self._press_at, self._press_n):
            dt = rel - at
            on = (dt >= 0) & (dt < self._press_len + PRESS_RAMP_S)
            if not on.any():
                continue
            ramp = np.clip(dt / PRESS_RAMP_S, 0, 1) * np.clip(
                (self._press_len + PRESS_RAMP_S - dt) / PRESS_RAMP_S, 0, 1
            )
            f = force * ramp * on
            row, col = divmod(int(cell), COLS)
            press[:, cell] += f
            strap = range(2 * (row // 2), 2 * (row // 2) + 2)
            for r, c in ((row - 1, col), (row + 1, col), (row, (col - 1) % COLS), (row, (col + 1) % COLS)):
                if r in strap:
                    press[:, r * COLS + c] += NEIGHBOUR_SHARE * f
        h.press_n = press
        return h
