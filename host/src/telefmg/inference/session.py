"""A band opened for a host model: the model loaded and checked against the band, the stream started at
the model's rate, the relaxed baseline captured; and what a donning-adapting model says of its state.
What `telefmg infer`, `teleop` and the view start from, with typed parameters."""

from __future__ import annotations

import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from telefmg.driver import RELAXED_FRAMES, RELAXED_MAX_SPREAD, Device
from telefmg.driver import open as open_device
from telefmg.errors import ErrorCode, TeleFMGError

from .donning import DonningAdapter
from .metadata import check_against_device, stale_calibration_note
from .runners import Runner, make_runner

__all__ = ["start_band", "adaptation_reporter", "say_on_stderr"]


def say_on_stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def start_band(
    port: str,
    model: str | Path,
    *,
    rate: float | None = None,
    baseline_frames: int = RELAXED_FRAMES,
    max_spread: int = RELAXED_MAX_SPREAD,
    track_drift: bool = False,
    say: Callable[[str], None] = say_on_stderr,
    dead_cells: Sequence[int] = (),
) -> tuple[Device, Runner]:
    """(band, runner): the band on `port` streaming at `rate` (default: the model's), its baseline
    captured over baseline_frames (0: the band's stored one, which must exist), the model checked
    against it. The band is closed again if any step fails."""
    runner: Runner = make_runner(model, rate, track_drift=track_drift)
    if dead_cells:
        from .dead_cells import DeadCells

        runner = DeadCells(runner, dead_cells)
        say(f"treating cells {sorted(set(dead_cells))} as dead")
    note = stale_calibration_note(runner.meta)
    if note:
        say(note)
    rate = rate or runner.meta["sample_rate_hz"]
    band: Device = open_device(port, low_latency=True)
    try:
        check_against_device(runner.meta, band.info, rate)
        band.start(int(rate))
        if baseline_frames:
            say(f"relax your arm: baseline over {baseline_frames} frames")
            band.capture_baseline(baseline_frames, max_spread)
        elif not band.baseline.valid:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "the band has no baseline; drop --baseline-frames 0")
    except BaseException:
        band.close()
        raise
    return band, runner


def adaptation_reporter(runner: Runner, say: Callable[[str], None] = say_on_stderr) -> Callable[..., None]:
    """A per-frame callback that says a donning-adapting model's state ("adapting: 42 s of 60") every
    10 s while it reads the first minute and once when it is done; a no-op for any other model."""
    from .dead_cells import unwrapped

    runner = unwrapped(runner)
    if not isinstance(runner, DonningAdapter):
        return lambda *_: None
    said = {"state": ""}

    def report(*_: object) -> None:
        state, every = runner.state, int(10 * runner.rate_hz)
        if state != said["state"] and (not runner.adapting or runner.frames % every == 1):
            say(state)
            said["state"] = state

    return report
