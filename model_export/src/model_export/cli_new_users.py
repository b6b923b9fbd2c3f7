"""`telefmg new-users | calibrate`: the new-user figures, and glove-free calibration for a person."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from telefmg.cliargs import whole

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser(
        "new-users",
        help="zero-shot multi-user model, glove-free calibration and the paper's fine-tuning, on the emulator",
        description="Generates the emulator's population data, trains a multi-user and a single-user TCN, "
        "and scores both, calibration and fine-tuning on users never seen (docs/RESULTS.md). Writes "
        "zero_shot_ratio, calib60_cut_percent (on the test frames every method shares, the donning's last "
        "minutes), calib60_cut_percent_soon (the 12 minutes right after the calibration), "
        "finetune5_cut_percent (5 % of the base data, spread over the donning) and "
        "finetune5_in_order_cut_percent (its first minutes) into bench/results.json. "
        "Reuses what WORK already holds; about 30 minutes on 2 cores from nothing.",
    )
    p.add_argument("--work", default="build/new-users", help="data, checkpoints and new_users.json")
    p.add_argument("--unseen", type=whole(1, 1000, "a user count"), default=10, help="unseen users")
    p.add_argument("--results", default="bench/results.json", help="the figures are merged into this JSON")
    p.set_defaults(func=cmd_new_users)
    from .cli_calibrate import register as register_calibrate

    register_calibrate(sub)


def cmd_new_users(args) -> int:
    from .new_users import FIGURES, Plan, run_new_users

    res = run_new_users(args.work, Plan(unseen=args.unseen), log=lambda s: print(s, file=sys.stderr, flush=True))
    path = Path(args.results)
    figures = json.loads(path.read_text()) if path.exists() else {}
    for k in FIGURES:
        figures[k] = round(res[k], 3)
        print(f"{k}: {res[k]:.3f}")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(figures, indent=1) + "\n")
    return 0
