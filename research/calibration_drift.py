"""Does the band's drift end glove-free calibration's gain, or the protocol's later phases?
The unseen users' donnings of `make new-users` (pop100.., 18 min: prompts, then the protocol) are made
again with the same seeds and the emulator's slow drifts off (FSR creep, skin warming, sweat, band
migration; everything else as calibrated), and both sets are scored in 4-minute spans after the
prompts: the multi-user model as it is and after calibration on that donning's prompts. If the late
spans' cut comes back with the drifts off, drift ended it. Needs `make new-users`' checkpoint.

Usage: .venv/bin/python -m research.calibration_drift [WORK] [USERS]   (WORK default build/new-users)
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from hil_sim.dataset import generate_dataset
from model_export.calibrate import calibrate_model, prompts_end_s
from model_export.data import Session, load_recordings

from .new_users import Plan, load_trained, mean_error_deg, split_unseen

DRIFTS = ("fsr_creep_per_decade", "skin_warming_k", "sweat_drift_sd", "migration_cm_per_hour")
SPAN_MIN = 4.0


def _without_drifts(out: Path, user: str, plan: Plan) -> Path:
    """The user's donning as new_users makes it, the drifts at 0."""
    path = out / f"{user}.h5"
    if path.exists():
        return path
    off = {d: 0.0 for d in DRIFTS}
    generate_dataset(out, user, 1, plan.unseen_min, scenario="prompted_protocol", seed=plan.seed + 500, effects=off)
    return path


def _spans(s: Session) -> list[Session]:
    assert s.t_s is not None
    after = np.flatnonzero(s.t_s > prompts_end_s())
    n = int(SPAN_MIN * 60 * s.rate_hz)
    idx = [after[k * n : (k + 1) * n] for k in range(len(after) // n)]
    return [Session(f"span{k}", s.user, s.x[i], s.y[i], s.rate_hz) for k, i in enumerate(idx)]


UNSEEN = ",".join(f"pop{k}" for k in range(100, 110))


def main(work: str = "build/new-users", users: str = UNSEEN) -> None:
    model, plan = load_trained(work), Plan()
    cuts: dict[str, list[list[float]]] = {"drifts on": [], "drifts off": []}
    for user in users.split(","):
        paths = {
            "drifts on": Path(work) / "data" / "unseen" / f"{user}.h5",
            "drifts off": _without_drifts(Path(work) / "data" / "no-drift", user, plan),
        }
        for label, path in paths.items():
            (session,) = load_recordings([path])
            calib = split_unseen(session, plan.test_min)[0]
            calibrated = calibrate_model(model, calib)
            errs = [(mean_error_deg(model, [sp]), mean_error_deg(calibrated, [sp])) for sp in _spans(session)]
            cuts[label].append([100 * (1 - c / z) for z, c in errs])
            print(json.dumps({"user": user, label: [[round(z, 2), round(c, 2)] for z, c in errs]}), flush=True)
    summary = {k: [round(float(np.mean(col)), 1) for col in zip(*v)] for k, v in cuts.items()}
    print(json.dumps({"mean cut percent per 4-minute span after the prompts": summary}))


if __name__ == "__main__":
    main(*sys.argv[1:])
