"""The self-test's guided part as the person sees it, in seconds from the first streamed frame.
The emulator's `selftest` person follows the same timeline (hil_sim/selftest_person.py)."""

from __future__ import annotations

from dataclasses import dataclass

from telefmg.protocol import BAND_CHANNELS, BAND_GRID_COLS

from .wiring import STRAPS

__all__ = ["Step", "guided_steps", "guided_seconds", "RELAX_S", "PRESS_EVERY_S", "BASELINE_WINDOW"]

RELAX_S = 2.0
POSE_MOVE_S, POSE_HOLD_S = 0.6, 1.4
PRESSES_START_S = RELAX_S + 2 * (POSE_MOVE_S + POSE_HOLD_S) + 0.5
# One cell lit at a time: 0.12 s to press, 0.28 s held, then the next; the scored part of each press
# is its hold (from 0.15 to 0.38 s), well inside a person's reaction to a light that moves on.
PRESS_EVERY_S, PRESS_WINDOW = 0.45, (0.15, 0.38)
POSE_WINDOW = (0.8, 1.9)  # of each pose step (move, then hold)
BASELINE_WINDOW = (0.5, RELAX_S)  # the relaxed frames every response is measured against


@dataclass(frozen=True)
class Step:
    kind: str  # relax, fist, open, press
    text: str  # what the person is shown
    start_s: float
    end_s: float
    window: tuple[float, float]  # the frames the verdicts read
    cell: int | None = None  # press: the channel whose cell is lit


def _cell_name(ch: int) -> str:
    row, col = divmod(ch, BAND_GRID_COLS)
    return f"{STRAPS[row // 2]} strap, row {row}, column {col}"


def guided_steps(press: bool) -> list[Step]:
    pose_end = RELAX_S + POSE_MOVE_S + POSE_HOLD_S
    steps = [
        Step("relax", "RELAX: forearm still on your lap, hand loose", 0.0, RELAX_S, BASELINE_WINDOW),
        Step(
            "fist",
            "FIST: close your hand firmly and hold",
            RELAX_S,
            pose_end,
            (RELAX_S + POSE_WINDOW[0], RELAX_S + POSE_WINDOW[1]),
        ),
        Step(
            "open",
            "OPEN WIDE: stretch the fingers apart and hold",
            pose_end,
            pose_end + POSE_MOVE_S + POSE_HOLD_S,
            (pose_end + POSE_WINDOW[0], pose_end + POSE_WINDOW[1]),
        ),
        Step(
            "relax", "RELAX", pose_end + POSE_MOVE_S + POSE_HOLD_S, PRESSES_START_S, (PRESSES_START_S, PRESSES_START_S)
        ),
    ]
    if press:
        for ch in range(BAND_CHANNELS):
            t = PRESSES_START_S + ch * PRESS_EVERY_S
            steps.append(
                Step(
                    "press",
                    f"PRESS cell {ch} ({_cell_name(ch)}) with a fingertip",
                    t,
                    t + PRESS_EVERY_S,
                    (t + PRESS_WINDOW[0], t + PRESS_WINDOW[1]),
                    ch,
                )
            )
    return steps


def guided_seconds(press: bool) -> float:
    """The person's time in the guided part."""
    return guided_steps(press)[-1].end_s
