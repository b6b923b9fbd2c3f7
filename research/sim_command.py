"""The emulator, run through its command (`telefmg sim-dataset`, from telefmg-sim), never imported:
the model tools stay a layer beside the emulator (`pip install telefmg-models[sim]`)."""

from __future__ import annotations

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.subcommand import run_command

__all__ = ["sim_dataset"]


def sim_dataset(*args: str) -> None:
    """`telefmg sim-dataset ARGS`; a clear error naming what to install when it cannot run."""
    r = run_command("sim-dataset", *args, provider="hil_sim")
    if r.returncode != 0:
        raise TeleFMGError(
            ErrorCode.SIM_UNAVAILABLE,
            f"`telefmg sim-dataset` failed ({r.stderr.strip() or r.returncode}); install telefmg-sim "
            "(pip install telefmg-models[sim]) and build its core (make native)",
        )
