"""`python -m research.task_oracle [--seeds 101] [--users train,user2] [--attempts 10] [--out DIR]`: the
ceiling of each Table III task for the shipped model: the same model also trained on the test donning's
own labelled attempts (its first half: `attempts` rounds of every task), then scored with the base model
on the second half, the same attempts for both. What the oracle cannot hold, no training of this model
on this band's signals will (short of a new architecture or more sensors)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hil_sim.scenarios import ATTEMPT
from model_export.data import Session
from model_export.finetune import finetune
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from research.command import run
from teleop.retarget import load_hand
from teleop.table3 import RATE_HZ, attempt_session
from teleop.taskeval import score_attempts
from teleop.taskworld import task_worlds


def _args(ap) -> None:
    ap.add_argument("--seeds", default="101")
    ap.add_argument("--users", default="train,user2")
    ap.add_argument("--attempts", type=int, default=10, help="rounds scored; as many again train the oracle")
    ap.add_argument("--epochs", type=int, default=8)
    ap.add_argument("--out", default="build/task-oracle")


def _main(args) -> int:
    model = TrainedModel.load(shipped_checkpoint())
    hand = load_hand("allegro")
    worlds = task_worlds(hand)
    result: dict = {}
    for seed in (int(s) for s in args.seeds.split(",")):
        for k, user in enumerate(args.users.split(",")):
            t, x, truth, scenario = attempt_session(user, 2 * args.attempts, seed + k)
            segments = scenario.segments
            split_t = segments[len(segments) // 2][0]  # the first half of the attempts trains the oracle
            first = int(np.searchsorted(t, split_t))
            oracle = finetune(
                model,
                [Session(f"{user}/attempts-first-half", user, x[:first], truth[:first], RATE_HZ)],
                epochs=args.epochs,
                lr=1e-4,
                seed=seed,
            )
            scored = [s for s in segments if s[0] >= split_t]
            row: dict = {}
            for col, m in (("base", model), ("oracle", oracle)):
                pred = m.predict(x)
                scores = score_attempts(t, pred, truth, scored, hand, worlds, ATTEMPT)
                row[col] = {task: int(sum(v)) for task, v in scores.items()}
                row[f"{col}_error_deg"] = round(float(np.abs(pred[first:] - truth[first:]).mean()), 2)
            result[f"{user} seed {seed}"] = row
            print(user, seed, {c: sum(row[c].values()) for c in ("base", "oracle")}, flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "task_oracle.json").write_text(json.dumps(result, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run("task_oracle", (__doc__ or "").split("\n\n")[0], _args, _main, argv)


if __name__ == "__main__":
    raise SystemExit(main())
