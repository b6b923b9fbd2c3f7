"""Choose glove-free calibration's pull toward no change on development users, who are in
neither the multi-user model's training set (pop0..pop15) nor the unseen users it is scored on
(pop100..): pop200..pop205, one 5.5-minute donning each (calibrate's prompts, then the protocol).
For each pull, the cut of the error on the last 4 minutes against the uncalibrated multi-user model.
Needs `make new-users`' checkpoint. Prints one JSON line per user, then the mean cut per pull.

Usage: .venv/bin/python -m research.calibration_dev [WORK] [PULLS]   (WORK default build/new-users)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from model_export.calibrate import calibrate_model
from model_export.data import load_recordings

from .new_users import load_trained, mean_error_deg, split_unseen
from .sim_command import sim_dataset

DEV_USERS = [f"pop{k}" for k in range(200, 206)]


def main(work: str = "build/new-users", pulls: str = "0.05,0.5,2") -> None:
    model = load_trained(work)
    out = Path(work) / "data" / "dev"
    cuts: dict[str, list[float]] = {p: [] for p in pulls.split(",")}
    for user in DEV_USERS:
        path = out / f"{user}.h5"
        if not path.exists():
            sim_dataset(
                *("--out", str(out), "--user", user, "--sessions", "1", "--minutes", "5.5"),
                *("--seed", "700", "--scenario", "prompted_protocol", "--jobs", "2"),
            )
        (session,) = load_recordings([path])
        calib, _, test, _ = split_unseen(session, 4.0)
        errors = {"none": mean_error_deg(model, [test])}
        for p in cuts:
            errors[f"pull {p}"] = mean_error_deg(calibrate_model(model, calib, {"pull": float(p)}), [test])
            cuts[p].append(100 * (1 - errors[f"pull {p}"] / errors["none"]))
        print(json.dumps({"user": user, **errors}), flush=True)
    print(json.dumps({f"pull {p}": {"mean_cut_percent": float(np.mean(v))} for p, v in cuts.items()}))


if __name__ == "__main__":
    main(*sys.argv[1:])
