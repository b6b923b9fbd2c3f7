"""`python -m research.lead_select --model shipped --model a.pt [--seeds 101,102] [--attempts 10]`:
the lag a person feels against the tasks the hand holds, model by model on the same attempts.

Per model: the successes per task over each user's attempts (as `telefmg table3` makes them, seed
plus the user's index), the mean angle error on those attempts, and the pose lag (prediction behind
the truth, research/lag.py) on natural motion: each user's protocol session of `--lag-minutes` (a
held pose has no lag to measure; the attempts' lag is kept in the JSON, `attempt_lags_ms`). The models
are meant to differ in one thing (the label lead they were trained with, `python -m
model_export.demo_model --label-lead-ms`), so the table says what that one thing buys and costs. Seeds
here are for choosing (validation); Table III's scored seeds are its own."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hil_sim.scenarios import ATTEMPT
from model_export.trained import TrainedModel
from research.command import run
from research.lag import pose_lag_ms
from teleop.retarget import load_hand
from teleop.table3 import RATE_HZ, attempt_session, emulated_session
from teleop.taskeval import score_attempts
from teleop.taskworld import task_worlds

WARM_UP = 64  # frames before the window is full: left out of the error and the lag


def _args(ap) -> None:
    ap.add_argument(
        "--model", action="append", required=True, help="a checkpoint (.pt), or 'shipped' for tcn_demo; once per model"
    )
    ap.add_argument("--seeds", default="101,102", help="attempt seeds (validation: never Table III's scored ones)")
    ap.add_argument("--users", default="train,user1,user2,user3,user4")
    ap.add_argument("--attempts", type=int, default=10)
    ap.add_argument("--lag-minutes", type=float, default=3.0, help="each user's protocol session the lag is taken on")
    ap.add_argument("--out", default="build/lead-select", help="the folder for lead_select.json")


def _load(spec: str) -> TrainedModel:
    if spec == "shipped":
        from model_export.registry import shipped_checkpoint

        return TrainedModel.load(shipped_checkpoint())
    return TrainedModel.load(spec)


def _new_row() -> dict:
    return {"success": {}, "attempts": {}, "errors": [], "lags": [], "attempt_lags": []}


def _main(args) -> int:
    models = {spec: _load(spec) for spec in args.model}
    hand = load_hand("allegro")
    worlds = task_worlds(hand)
    rows = {spec: _new_row() for spec in models}
    for seed in (int(s) for s in args.seeds.split(",")):
        for k, user in enumerate(args.users.split(",")):
            t, x, truth, scenario = attempt_session(user, args.attempts, seed + k)
            _, x_free, truth_free = emulated_session(user, 500 + seed + k, args.lag_minutes, "protocol")
            for spec, model in models.items():
                row, pred = rows[spec], model.predict(x)
                scores = score_attempts(t, pred, truth, scenario.segments, hand, worlds, ATTEMPT)
                for task, v in scores.items():
                    row["success"][task] = row["success"].get(task, 0) + int(sum(v))
                    row["attempts"][task] = row["attempts"].get(task, 0) + len(v)
                row["errors"].append(float(np.abs(pred[WARM_UP:] - truth[WARM_UP:]).mean()))
                row["attempt_lags"].append(pose_lag_ms(pred[WARM_UP:], truth[WARM_UP:], RATE_HZ))
                free = model.predict(x_free)
                row["lags"].append(pose_lag_ms(free[WARM_UP:], truth_free[WARM_UP:], RATE_HZ))
                won = sum(int(sum(v)) for v in scores.values())
                print(user, seed, spec, won, f"lag {row['lags'][-1]:.1f} ms", flush=True)
    summary = {
        spec: {
            "successes": sum(r["success"].values()),
            "attempts": sum(r["attempts"].values()),
            "success": r["success"],
            "attempts_by_task": r["attempts"],
            "error_deg": round(float(np.mean(r["errors"])), 2),
            "lag_ms_median": round(float(np.median(r["lags"])), 1),
            "lags_ms": [round(v, 1) for v in r["lags"]],
            "attempt_lags_ms": [round(v, 1) for v in r["attempt_lags"]],
        }
        for spec, r in rows.items()
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "lead_select.json").write_text(json.dumps(summary, indent=1))
    for spec, s in summary.items():
        print(f"{spec}: {s['successes']} of {s['attempts']}, {s['error_deg']} deg, lag {s['lag_ms_median']} ms")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run("lead_select", (__doc__ or "").split("\n\n")[0], _args, _main, argv)


if __name__ == "__main__":
    raise SystemExit(main())
