"""A multi-user model on new donnings of its own users and on users it never saw, with and without the
donning adaptation: the ladder's rows (c) and (d) for a model trained on many virtual users
(`new_user_adapt_ratio`: unseen users' error over the training users' new-donning error).
Data: pop0..pop15, 3 donnings of 4 minutes each (2 train, the third held out: 4 users' for validation,
12 users' scored), unseen pop100..pop109, one 5-minute donning each.
Usage: .venv/bin/python -m research.multi_user_ladder [WORK] [UNSEEN_MINUTES] [KINDS]
(build/multi-user-ladder, 5, every kind: plain, donning normalisation, conditioning, alignment;
about 12 min for four kinds)"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from model_export.augment import parse_augment
from model_export.config import TrainConfig
from model_export.data import Session, load_recordings
from model_export.ladder import Ladder

from .sim_command import sim_dataset

KINDS = ("tcn", "tcn+donning", "fcnn", "fcnn+donning", "tcn+film", "fcnn+film", "tcn+coral", "fcnn+coral")


def _sim(out: Path, user: str, sessions: int, minutes: float, seed: int) -> Path:
    path = out / f"{user}.h5"
    if not path.exists():
        sim_dataset(*("--out", str(out), "--user", user, "--sessions", str(sessions), "--minutes", str(minutes)),
                    *("--seed", str(seed), "--jobs", "2"))  # fmt: skip
    return path


def main(work: str = "build/multi-user-ladder", unseen_minutes: str = "5", kinds: str = ",".join(KINDS)) -> None:
    w = Path(work)
    train: list[Session] = []
    val: list[Session] = []
    test: list[Session] = []
    for k in range(16):
        s = load_recordings([_sim(w / "pop", f"pop{k}", 3, 4.0, 0)])
        train += s[:2]
        (val if k >= 12 else test).append(s[2])
    minutes = float(unseen_minutes)  # the protocol's phases scale with a session's length (hil_sim/scenarios.py)
    where = w / ("unseen" if minutes == 5.0 else f"unseen-{minutes:g}min")
    unseen = [load_recordings([_sim(where, f"pop{k}", 1, minutes, 500)])[0] for k in range(100, 110)]
    tcfg = TrainConfig(epochs=10, max_steps_per_epoch=300, seed=0, augment=parse_augment("physics").as_dict())
    lad = Ladder(train, val, test, unseen, tcfg, log=lambda m: print(m, file=sys.stderr, flush=True))
    chosen = tuple(kinds.split(","))
    lad.run(chosen, within=False)
    out = {
        k: {
            "new_donnings_deg": lad.mean("new_donning", k),
            "unseen_users_deg": lad.mean("new_user", k),
            "new_user_adapt_ratio": lad.mean("new_user", k) / lad.mean("new_donning", k),
        }
        for k in chosen
    }
    (w / f"multi_user_ladder_unseen_{minutes:g}min{'' if chosen == KINDS else '_' + '_'.join(chosen)}.json").write_text(
        json.dumps(out, indent=1)
    )
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:])
