"""The paper's measurements on the calibrated emulator, for docs/RESULTS.md ("Paper vs the calibrated
emulator"): Table I and II (six models, the paper's protocol), new users before and after fine-tuning
(lr 1e-5, 8 epochs, 1-10 % of the base data), permutation importance. Table III is `make table3`.
Usage: .venv/bin/python -m research.paper_sim [OUT]   (OUT default build/paper-sim); about 25 minutes
on 2 cores."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from telefmg.subcommand import run_command

MINUTES = "10.6375"  # 25,530 frames at 40 Hz, the paper's session


def telefmg(command: str, *args: str) -> None:
    """`telefmg COMMAND ARGS`, its output shown; a failure stops the run."""
    if command == "sim-dataset":
        r = run_command(command, *args, provider="hil_sim")
    else:
        r = run_command(command, *args, provider="model_export")
    print(r.stdout, end="", flush=True)
    if r.returncode:
        sys.exit(f"telefmg {command} failed: {r.stderr.strip()}")


def main(out: str = "build/paper-sim") -> None:
    o = Path(out)
    telefmg("sim-dataset", "--out", f"{o}/data", "--user", "train", "--sessions", "20", "--minutes", MINUTES,
            "--seed", "0", "--jobs", "2", "--force")  # fmt: skip
    telefmg("benchmark", "--data", f"{o}/data/train.h5", "--test-sessions", "5", "--epochs", "10",
            "--max-steps", "300", "--no-progress", "--out", f"{o}/bench")  # fmt: skip
    frames = str(json.loads((o / "bench" / "benchmark.json").read_text())["train_frames"])
    for user in ("user1", "user2", "user3", "user4"):
        telefmg("sim-dataset", "--out", f"{o}/new", "--user", user, "--sessions", "4", "--minutes", "5",
                "--seed", "50", "--jobs", "2", "--force")  # fmt: skip
        telefmg("finetune", "--model", f"{o}/bench/tcn.pt", "--base-training-frames", frames,
                "--data", f"{o}/new/{user}.h5", "--out", f"{o}/finetune-{user}")  # fmt: skip
    telefmg("importance", "--data", f"{o}/data/train.h5", "--test-sessions", "5", "--model", f"{o}/bench/tcn.pt",
            "--out", f"{o}/importance")  # fmt: skip


if __name__ == "__main__":
    main(*sys.argv[1:])
