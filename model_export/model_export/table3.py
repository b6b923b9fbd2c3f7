"""Table III: task success in simulation. The virtual user (hil_sim `attempts` scenario) performs each
gesture and grasp `attempts` times; a model's predictions drive the simulated Allegro hand through
the same retargeting and safety rules as teleoperation; each attempt is scored.

- Gesture: success if, for at least 1 s of the hold, the hand's joints are within POSE_TOL_RAD (mean
  absolute) of the user's actual pose retargeted onto the same hand.
- Grasp: physics (telefmg.taskworld): the object held against gravity for 2 s after a lift.

Columns: each user with the base model ("before"), each new user after fine-tuning on a short
recording of the paper's protocol ("after"), and the virtual user's exact angles ("exact": the
harness's own ceiling, no model in the loop).
"""
from __future__ import annotations

import time

import numpy as np

from hil_sim.dataset import run_session
from hil_sim.scenarios import ATTEMPT, GESTURES, GRASPS, attempts_round_s, make_scenario
from telefmg.retarget import load_hand, retarget
from telefmg.safety import SafetyFilter
from telefmg.taskworld import GraspWorld

from .data import Normalizer, Session
from .finetune import finetune
from .train import predict

__all__ = ["run_table3", "score_attempts", "markdown_table3", "POSE_TOL_RAD"]

POSE_TOL_RAD, POSE_OK_S = 0.3, 1.0
RATE_HZ = 40


def _attempt_session(user: str, rounds: int, seed: int):
    """The user's attempts at every task: (t s, calibrated (T, 4, 7), exact angles, scenario)."""
    minutes = (8.0 + rounds * attempts_round_s() + 1.0) / 60.0
    band, _, truth, _ = run_session(user, seed, minutes, RATE_HZ, "attempts")
    applied = (band.flags & 0x04) != 0
    first = int(np.argmax(applied))
    t = band.t_device_us[first:] / 1e6
    x = band.calibrated[first:].reshape(-1, 4, 7).astype(np.float32)
    return t, x, truth[first:], make_scenario("attempts", minutes, seed)


def _commands(t: np.ndarray, angles: np.ndarray, hand) -> np.ndarray:
    safety = SafetyFilter(hand)
    return np.array([safety.update(ti, retarget(a, hand)) for ti, a in zip(t, angles)])


def score_attempts(t: np.ndarray, angles: np.ndarray, truth: np.ndarray, segments, hand, worlds: dict) -> dict:
    """Per task, one bool per attempt. angles: (T, 10) deg driving the hand; truth: the user's."""
    q = _commands(t, angles, hand)
    out: dict[str, list[bool]] = {name: [] for name in list(GESTURES) + list(GRASPS)}
    for a, b, name in segments:
        if name not in out or a < t[0]:
            continue
        if name in GRASPS:
            pre = ATTEMPT["preshape_move_s"] + ATTEMPT["preshape_hold_s"]
            release = a + pre + ATTEMPT["close_s"] + 0.4
            sel = (t >= a - 0.2) & (t <= b)
            res = worlds[name].attempt(t[sel], q[sel], (a + 0.1, a + pre - 0.1), release)
            out[name].append(res["held"])
        else:
            hold_start, hold_end = a + ATTEMPT["close_s"], a + ATTEMPT["close_s"] + ATTEMPT["hold_s"]
            sel = (t >= a - 0.2) & (t <= hold_end)
            joints = worlds[None].track(t[sel], q[sel])
            ts = t[sel]
            win = (ts >= hold_start + 0.3) & (ts <= hold_end - 0.2)
            goal = retarget(truth[sel][win].mean(0), hand)
            within = np.abs(joints[win] - goal).mean(1) < POSE_TOL_RAD
            out[name].append(bool(within.sum() / RATE_HZ >= POSE_OK_S))
    return out


def _rates(results: dict) -> dict:
    return {k: {"success": int(sum(v)), "attempts": len(v)} for k, v in results.items()}


def _protocol_sessions(user: str, minutes: float, seed: int) -> list[Session]:
    band, _, truth, _ = run_session(user, seed, minutes, RATE_HZ, "protocol")
    applied = (band.flags & 0x04) != 0
    first = int(np.argmax(applied))
    x = band.calibrated[first:].reshape(-1, 4, 7).astype(np.float32)
    return [Session(f"{user}/finetune", user, x, truth[first:].astype(np.float32), RATE_HZ)]


def run_table3(model, cfg, norm: Normalizer, users=("train", "user1", "user2", "user3", "user4"),
               attempts: int = 20, finetune_minutes: float = 5.0, epochs: int = 8, lr: float = 1e-4,
               seed: int = 7, log=print) -> dict:
    """Success counts per column and task, mean angle errors, settings and timings."""
    hand = load_hand("allegro")
    worlds = {None: GraspWorld(hand, None)}
    worlds.update({name: GraspWorld(hand, name, retarget(pose, hand)) for name, (pose, _) in GRASPS.items()})
    table, errors = {}, {}
    t0 = time.time()
    for k, user in enumerate(users):
        t, x, truth, scenario = _attempt_session(user, attempts, seed + k)
        models = {"before": model}
        if user != "train":
            pool = _protocol_sessions(user, finetune_minutes, 1000 + seed + k)
            models["after"] = finetune(model, cfg, pool, norm, epochs=epochs, lr=lr, seed=seed)
        for tag, m in models.items():
            pred = norm.y_inverse(predict(m, cfg, norm.x(x)))
            errors[f"{user} {tag}"] = float(np.abs(pred - truth)[64:].mean())
            table[f"{user} {tag}"] = _rates(score_attempts(t, pred, truth, scenario.segments, hand, worlds))
            log(f"table3: {user} {tag}: error {errors[f'{user} {tag}']:.2f} deg, "
                f"{sum(r['success'] for r in table[f'{user} {tag}'].values())} successes ({time.time() - t0:.0f} s)")
        if k == 0:
            table["exact angles"] = _rates(score_attempts(t, truth, truth, scenario.segments, hand, worlds))
    return {"table": table, "angle_error_deg": errors, "seconds": time.time() - t0,
            "settings": {"attempts": attempts, "finetune_minutes": finetune_minutes, "epochs": epochs, "lr": lr,
                         "seed": seed, "pose_tolerance_rad": POSE_TOL_RAD, "hand": "allegro"}}


def markdown_table3(result: dict) -> str:
    table, err = result["table"], result["angle_error_deg"]
    cols = list(table)
    tasks = list(next(iter(table.values())))
    lines = ["| task | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for task in tasks:
        cells = [f"{100 * table[c][task]['success'] / max(table[c][task]['attempts'], 1):.0f}%" for c in cols]
        lines.append(f"| {task.replace('_', ' ')} | " + " | ".join(cells) + " |")
    for label, names in (("gestures", GESTURES), ("grasps", GRASPS)):
        cells = []
        for c in cols:
            s = sum(table[c][n]["success"] for n in names)
            a = sum(table[c][n]["attempts"] for n in names)
            cells.append(f"**{100 * s / max(a, 1):.0f}%**")
        lines.append(f"| **all {label}** | " + " | ".join(cells) + " |")
    lines.append("| angle error (deg) | " + " | ".join(f"{err.get(c, 0.0):.2f}" for c in cols) + " |")
    return "\n".join(lines) + "\n"
