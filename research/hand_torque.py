"""`python -m research.hand_torque [--seeds 7,8,9] [--attempts 20] [--out DIR]`: the exact-angles column
of Table III on the Allegro hand as published (no torque limit) and with each actuator limited as the
real hand's driver limits its motor current (hands/allegro.json `torque_limit_nm`), on the same
attempts, and the largest torque each joint asked for in the unlimited hand's grasps."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np

from hil_sim.scenarios import ATTEMPT
from research.command import run
from teleop.retarget import HandConfig, load_hand
from teleop.table3 import attempt_session, success_pct
from teleop.taskeval import score_attempts
from teleop.taskworld import task_worlds


def as_published(hand: HandConfig) -> HandConfig:
    """The same hand with its actuators' force unlimited, as the published model has them."""
    raw = copy.deepcopy(hand.raw)
    raw["adapt"].pop("torque_limit_nm", None)
    return HandConfig(hand.name, hand.joint_names, hand.lower, hand.upper, raw, hand.path)


def peak_torques(worlds: dict, t, truth, segments, hand) -> dict[str, float]:
    """The largest |actuator force| (N m) per joint over the grasp attempts, from the worlds' records."""
    from teleop.taskeval import commands

    q = commands(t, truth, hand)
    peak = np.zeros(len(hand.joint_names))
    for a, b, name in segments:
        if name not in worlds or name is None or a < t[0] or a >= t[-1]:
            continue
        world = worlds[name]
        pre = ATTEMPT["preshape_move_s"] + ATTEMPT["preshape_hold_s"]
        sel = (t >= a - 0.2) & (t <= b)
        forces: list = []
        world.attempt(t[sel], q[sel], (a + 0.1, a + pre - 0.1), a + pre + ATTEMPT["close_s"] + 0.4, forces=forces)
        peak = np.maximum(peak, np.abs(np.asarray(forces)).max(0))
    return dict(zip(hand.joint_names, np.round(peak, 3).tolist()))


def _args(ap) -> None:
    ap.add_argument("--seeds", default="7,8,9")
    ap.add_argument("--attempts", type=int, default=20)
    ap.add_argument("--out", default="build/hand-torque")


def _main(args) -> int:
    limited = load_hand("allegro")
    published = as_published(limited)
    hands = {"as published": (published, task_worlds(published)), "torque-limited": (limited, task_worlds(limited))}
    result: dict = {"seeds": {}, "limits_nm": limited.raw["adapt"]["torque_limit_nm"]}
    for seed in (int(s) for s in args.seeds.split(",")):
        t, _, truth, scenario = attempt_session("train", args.attempts, seed)
        row: dict = {}
        for label, (hand, worlds) in hands.items():
            scores = score_attempts(t, truth, truth, scenario.segments, hand, worlds, ATTEMPT)
            row[label] = {k: int(sum(v)) for k, v in scores.items()}
            row[label]["all_pct"] = round(
                success_pct({k: {"success": sum(v), "attempts": len(v)} for k, v in scores.items()}), 1
            )
        row["peak_torque_nm_as_published"] = peak_torques(
            hands["as published"][1], t, truth, scenario.segments, published
        )
        result["seeds"][seed] = row
        print(seed, {k: row[k]["all_pct"] for k in hands}, flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "hand_torque.json").write_text(json.dumps(result, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run("hand_torque", (__doc__ or "").split("\n\n")[0], _args, _main, argv)


if __name__ == "__main__":
    raise SystemExit(main())
