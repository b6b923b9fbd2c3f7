"""`python -m research.task_loss [--out DIR] [--seeds 101,102] [--users train,user1] [--attempts 10]`:
where Table III's tasks are lost, before anything is changed to win them back.

For each user and seed: the user's attempts at every task (as `telefmg table3` makes them), the shipped
model's predictions, and per task:
- success with the predictions as they are, with them snapped to the named poses (teleop/pose_snap.py),
  and with the user's exact angles (the harness's own ceiling);
- at the moment a gesture is scored (its hold window), each human joint's error against the truth
  (deg), and the robot joint that misses its goal most (rad; the rule is on their mean, 0.3 rad);
- how far each attempt's pose is from anything the shipped model's training data held (the nearest
  label of the recipe's own sessions, model_export/demo_recipe, their scenarios replayed without the
  band: mean absolute degrees over the ten joints): what the model never saw.
Seeds here are for measuring and choosing (validation); the scored seeds are Table III's own."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from hil_sim.scenarios import ATTEMPT
from hil_sim.users import get_user
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from research.command import run
from telefmg.hand.joints import JOINT_NAMES
from telefmg.hand.poses import GESTURES
from teleop.pose_snap import SnapConfig, snap_sequence
from teleop.retarget import load_hand, retarget
from teleop.table3 import attempt_session
from teleop.taskeval import commands, score_attempts
from teleop.taskworld import task_worlds


def hold_windows(t: np.ndarray, segments) -> dict[str, list[np.ndarray]]:
    """Per gesture, the frames of each attempt's scored hold (as taskeval scores it)."""
    out: dict[str, list[np.ndarray]] = {}
    for a, _, name in segments:
        if name not in GESTURES or a < t[0] or a >= t[-1]:
            continue
        start = a + ATTEMPT["close_s"] + 0.3
        end = a + ATTEMPT["close_s"] + ATTEMPT["hold_s"] - 0.2
        out.setdefault(name, []).append((t >= start) & (t <= end))
    return out


def gesture_errors(t, pred, truth, segments, hand) -> dict[str, dict]:
    """Per gesture: the mean error of each human joint over the holds (deg), and the robot joint whose
    command misses its goal most often (rad, over the holds' frames)."""
    q = commands(t, pred, hand)
    out: dict[str, dict] = {}
    for name, wins in hold_windows(t, segments).items():
        human = np.mean([np.abs(pred[w] - truth[w]).mean(0) for w in wins if w.any()], 0)
        robot = np.mean([np.abs(q[w] - retarget(truth[w].mean(0), hand)).mean(0) for w in wins if w.any()], 0)
        out[name] = {
            "human_joint_error_deg": {j: round(float(e), 1) for j, e in zip(JOINT_NAMES, list(human))},
            "worst_robot_joint": hand.joint_names[int(np.argmax(robot))],
            "worst_robot_joint_rad": round(float(robot.max()), 3),
            "robot_mean_rad": round(float(robot.mean()), 3),
        }
    return out


def coverage(train_labels: np.ndarray, t, truth, segments) -> dict[str, float]:
    """Per task, the median over attempts of the distance (mean abs deg) from the attempt's held pose to
    the nearest label the training data holds."""
    out: dict[str, list[float]] = {}
    sub = train_labels[:: max(1, len(train_labels) // 40000)]
    for a, b, name in segments:
        if name == "relax" or a < t[0] or a >= t[-1]:
            continue
        held = truth[(t >= a + ATTEMPT["close_s"]) & (t <= b)]
        if len(held):
            out.setdefault(name, []).append(float(np.abs(sub - held.mean(0)).mean(1).min()))
    return {k: round(float(np.median(v)), 1) for k, v in out.items()}


def recipe_labels(rate_hz: float = 40.0) -> np.ndarray:
    """The true angles of the shipped model's training sessions (demo_recipe: `telefmg sim-dataset`
    seeds each session seed * 1000 + k), from their scenarios alone."""
    from hil_sim.scenarios import make_scenario
    from model_export.demo_recipe import RECORDINGS

    out = []
    for _, options in RECORDINGS:
        opt = dict(zip(options[::2], options[1::2]))
        minutes, seed = float(opt["--minutes"]), int(opt["--seed"])
        for k in range(int(opt["--sessions"])):
            motion = make_scenario(
                opt.get("--scenario", "protocol"), minutes, seed * 1000 + k, user=get_user(opt["--user"])
            )
            out.append(motion.sample(np.arange(0, minutes * 60, 1 / rate_hz)).angles)
    return np.concatenate(out)


def _args(ap) -> None:
    ap.add_argument("--out", default="build/task-loss", help="the folder for task_loss.json")
    ap.add_argument("--seeds", default="101,102", help="attempt seeds (validation: never Table III's scored ones)")
    ap.add_argument("--users", default="train,user1,user2,user3,user4")
    ap.add_argument("--attempts", type=int, default=10)


def _main(args) -> int:
    model = TrainedModel.load(shipped_checkpoint())
    hand = load_hand("allegro")
    worlds = task_worlds(hand)
    labels = recipe_labels()
    result: dict = {}
    for seed in (int(s) for s in args.seeds.split(",")):
        for k, user in enumerate(args.users.split(",")):
            t, x, truth, scenario = attempt_session(user, args.attempts, seed + k)
            pred = model.predict(x)
            runs = {"predicted": pred, "snapped": snap_sequence(t, pred, SnapConfig()), "exact": truth}
            row: dict = {
                col: {
                    k2: sum(v)
                    for k2, v in score_attempts(t, a, truth, scenario.segments, hand, worlds, ATTEMPT).items()
                }
                for col, a in runs.items()
            }
            row["gesture_errors"] = gesture_errors(t, pred, truth, scenario.segments, hand)
            row["coverage_deg"] = coverage(labels, t, truth, scenario.segments)
            result[f"{user} seed {seed}"] = row
            print(user, seed, {c: sum(row[c].values()) for c in runs}, flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "task_loss.json").write_text(json.dumps(result, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    return run("task_loss", (__doc__ or "").split("\n\n")[0], _args, _main, argv)


if __name__ == "__main__":
    raise SystemExit(main())
