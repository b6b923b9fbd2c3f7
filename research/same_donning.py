"""`python -m research.same_donning [--seeds 7] [--users user1,user2,user3,user4] [--attempts 20]`: the
shipped model fine-tuned in the same donning as the attempts (the user puts the band on, follows the
calibration prompts, moves through 5 minutes of the protocol with the glove, then attempts every
task), against Table III's `after`, which fine-tunes on another donning. Columns per user: as it is,
glove-free calibration, the paper's recipe, the guarded fine-tuning (judged by the robot pose)."""

from __future__ import annotations

import json
from pathlib import Path

from hil_sim.scenarios import ATTEMPT
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from research.command import run
from teleop.retarget import load_hand
from teleop.table3 import emulated_session, pose_judge, success_pct, success_rates
from teleop.table3_new_users import new_user_columns
from teleop.taskworld import task_worlds


def _args(ap) -> None:
    ap.add_argument("--seeds", default="7")
    ap.add_argument("--users", default="user1,user2,user3,user4")
    ap.add_argument("--attempts", type=int, default=20)
    ap.add_argument("--out", default="build/same-donning")


def _main(args) -> int:
    model = TrainedModel.load(shipped_checkpoint())
    hand = load_hand("allegro")
    worlds = task_worlds(hand)
    guard = {**pose_judge(hand), "epochs": 8, "lr": 1e-4}
    result: dict = {}
    for seed in (int(s) for s in args.seeds.split(",")):
        for k, user in enumerate(args.users.split(",")):
            cols = new_user_columns(
                user,
                seed + k + 100,
                model,
                hand,
                worlds,
                args.attempts,
                emulated_session,
                success_rates,
                ATTEMPT,
                print,
                guard=guard,
            )
            row = {
                col.split(" ", 1)[1]: {"rates": rates, "error_deg": round(err, 2)} for col, (rates, err) in cols.items()
            }
            result[f"{user} seed {seed}"] = row
            print(user, seed, {tag: round(success_pct(v["rates"]), 1) for tag, v in row.items()}, flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "same_donning.json").write_text(json.dumps(result, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run("same_donning", (__doc__ or "").split("\n\n")[0], _args, _main, argv)


if __name__ == "__main__":
    raise SystemExit(main())
