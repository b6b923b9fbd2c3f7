"""The recipe of the shipped demo models (`make model`), written once: the emulator recordings it trains
on, the session kept for validation, and the training. `python -m model_export.demo_recipe DIR` records
the data (the Makefile runs it), `demo_model` trains by it, and the studies read it
(research/shipped_models.py trains its oracle the same way). Importable without torch."""

from __future__ import annotations

import sys
from pathlib import Path

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.subcommand import run_command

from .data import Session

__all__ = ["RECORDINGS", "VAL_SESSION", "EPOCHS", "SEED", "LABEL_LEAD_MS", "ARCH", "recordings", "record", "split"]

# (folder, `telefmg sim-dataset` options): the train user's protocol, then its gestures and grasps
RECORDINGS = (
    ("protocol", ("--user", "train", "--sessions", "15", "--minutes", "10.6375", "--seed", "100")),
    ("tasks", ("--user", "train", "--sessions", "3", "--minutes", "5", "--scenario", "tasks", "--seed", "200")),
)
VAL_SESSION = 15  # 1-based, over the recordings in order: the protocol's last session
EPOCHS = 15  # full passes, early stopping on the validation session
SEED = 0
# The plain model learns each label 50 ms later (two frames at 40 Hz): chosen among 0, 25, 50 and 75 ms
# by Table III's successes on validation seeds (docs/RESULTS.md, "The label lead and the tasks")
LABEL_LEAD_MS = 50.0
ARCH = "tcn"


def recordings(folder: str | Path) -> list[Path]:
    """The recipe's HDF5 files under folder, in the order the sessions are counted."""
    return [Path(folder) / name / "train.h5" for name, _ in RECORDINGS]


def record(folder: str | Path, jobs: int = 2) -> list[Path]:
    """Records the recipe's data on the emulator (`telefmg sim-dataset`) into folder."""
    for name, options in RECORDINGS:
        r = run_command(
            "sim-dataset", "--out", str(Path(folder) / name), *options, "--jobs", str(jobs), provider="hil_sim"
        )
        if r.returncode != 0:
            raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, f"`telefmg sim-dataset` failed: {r.stderr.strip()}")
        print(r.stdout.strip(), flush=True)
    return recordings(folder)


def split(sessions: list[Session], val_session: int = VAL_SESSION) -> tuple[list[Session], list[Session]]:
    """(train, [validation]): the validation session (1-based) kept out of training."""
    return [s for i, s in enumerate(sessions) if i != val_session - 1], [sessions[val_session - 1]]


if __name__ == "__main__":
    record(sys.argv[1] if len(sys.argv) > 1 else "build/model-data")
