"""`python -m research.snap_select [--seeds 101,102] [--users train,user1,user2,user3,user4] [--attempts 10]`:
the pose snapper's settings chosen on validation seeds (never Table III's scored ones): each candidate
(which poses it knows, its enter and exit distances) scored on the same attempts and predictions as
the continuous output; the result says whether any setting holds more tasks than no snapper."""

from __future__ import annotations

import json
from pathlib import Path

from hil_sim.scenarios import ATTEMPT
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from research.command import run
from teleop.pose_snap import SnapConfig, snap_sequence
from teleop.retarget import load_hand
from teleop.table3 import attempt_session
from teleop.taskeval import score_attempts
from teleop.taskworld import task_worlds

CANDIDATES = {
    "tasks 20/30 (default)": SnapConfig(),
    "tasks 12/18": SnapConfig(enter_deg=12, exit_deg=18, margin_deg=6),
    "gestures 20/30": SnapConfig(poses="gestures"),
    "gestures 12/18": SnapConfig(enter_deg=12, exit_deg=18, margin_deg=6, poses="gestures"),
    "grasps 20/30": SnapConfig(poses="grasps"),
    "grasps 12/18": SnapConfig(enter_deg=12, exit_deg=18, margin_deg=6, poses="grasps"),
}


def _args(ap) -> None:
    ap.add_argument("--seeds", default="101,102")
    ap.add_argument("--users", default="train,user1,user2,user3,user4")
    ap.add_argument("--attempts", type=int, default=10)
    ap.add_argument("--out", default="build/snap-select")
    ap.add_argument("--only", default=None, help="comma-separated candidate names to score (default: all)")


def _main(args) -> int:
    candidates = CANDIDATES if not args.only else {n: CANDIDATES[n] for n in args.only.split(",")}
    model = TrainedModel.load(shipped_checkpoint())
    hand = load_hand("allegro")
    worlds = task_worlds(hand)
    totals: dict[str, int] = {"continuous": 0, **{name: 0 for name in candidates}}
    rows: dict = {}
    for seed in (int(s) for s in args.seeds.split(",")):
        for k, user in enumerate(args.users.split(",")):
            t, x, truth, scenario = attempt_session(user, args.attempts, seed + k)
            pred = model.predict(x)
            outputs = {"continuous": pred, **{n: snap_sequence(t, pred, c) for n, c in candidates.items()}}
            row = {}
            for name, out in outputs.items():
                scores = score_attempts(t, out, truth, scenario.segments, hand, worlds, ATTEMPT)
                row[name] = {task: int(sum(v)) for task, v in scores.items()}
                totals[name] += sum(row[name].values())
            rows[f"{user} seed {seed}"] = row
            print(user, seed, {n: sum(r.values()) for n, r in row.items()}, flush=True)
    best = max(totals, key=lambda n: totals[n])
    result = {"totals": totals, "best": best, "rows": rows, "candidates": {n: vars(c) for n, c in candidates.items()}}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "snap_select.json").write_text(json.dumps(result, indent=1))
    print(json.dumps({"totals": totals, "best": best}))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run("snap_select", (__doc__ or "").split("\n\n")[0], _args, _main, argv)


if __name__ == "__main__":
    raise SystemExit(main())
