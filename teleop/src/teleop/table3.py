"""Table III: task success in simulation. The virtual user (hil_sim `attempts` scenario) performs each
gesture and grasp `attempts` times; a model's predictions drive the simulated Allegro hand through
the same retargeting and safety rules as teleoperation; each attempt is scored.

- Gesture: success if, for at least 1 s of the hold, the hand's joints are within POSE_TOL_RAD (mean
  absolute) of the user's actual pose retargeted onto the same hand.
- Grasp: physics (telefmg.taskworld): the object held against gravity for 2 s after a lift.

Columns: each user with the base model ("before"), each new user after fine-tuning on a short
recording of their own from another session (the paper's protocol and a few of each task: "after"),
and the virtual user's exact angles ("exact angles": the harness's own ceiling, no model in the loop).
"""

from __future__ import annotations

import sys
import time
from dataclasses import asdict

import numpy as np

from hil_sim.dataset import run_session
from hil_sim.scenarios import ATTEMPT, attempts_round_s, make_scenario
from model_export.data import Session
from model_export.evaluate import WARMUP
from model_export.finetune import finetune
from model_export.guarded_finetune import guarded_finetune
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from telefmg.hand.poses import GESTURES, GRASPS
from telefmg.protocol import Flag

from .pose_snap import SnapConfig, snap_sequence
from .retarget import load_hand
from .table3_figures import on_device_gaps, success_pct
from .taskeval import POSE_TOL_RAD, pose_miss_percent, score_attempts
from .taskworld import task_worlds

__all__ = [
    "run_table3",
    "run_table3_for_model",
    "markdown_table3",
    "on_device_gaps",
    "success_pct",
    "attempt_session",
    "emulated_session",
    "success_rates",
    "pose_judge",
]

RATE_HZ = 40


def emulated_session(user: str, seed: int, minutes: float, scenario: str):
    """One emulated session from its baseline on: (t s, calibrated (T, 4, 7), exact angles)."""
    band, _, truth, _ = run_session(user, seed, minutes, RATE_HZ, scenario)
    first = int(np.argmax((band.flags & Flag.BASELINE_APPLIED) != 0))
    x = band.calibrated[first:].reshape(-1, 4, 7).astype(np.float32)
    return band.t_device_us[first:] / 1e6, x, truth[first:].astype(np.float32)


def attempt_session(user: str, rounds: int, seed: int):
    """The user's attempts at every task: (t s, calibrated (T, 4, 7), exact angles, scenario)."""
    minutes = (8.0 + rounds * attempts_round_s() + 1.0) / 60.0
    return (*emulated_session(user, seed, minutes, "attempts"), make_scenario("attempts", minutes, seed))


def success_rates(results: dict) -> dict:
    return {k: {"success": int(sum(v)), "attempts": len(v)} for k, v in results.items()}


def _finetune_sessions(user: str, minutes: float, seed: int, scenarios=("protocol", "tasks")) -> list[Session]:
    """What a new user records to fine-tune, in a session of its own: the paper's protocol and a few
    of each task, `minutes` split 60/40 between them."""
    out = []
    for k, scenario in enumerate(scenarios):
        share = minutes * (0.6 if scenario == "protocol" else 0.4) if len(scenarios) > 1 else minutes
        _, x, y = emulated_session(user, seed + k, share, scenario)
        out.append(Session(f"{user}/finetune-{scenario}", user, x, y, RATE_HZ))
    return out


def run_table3(
    model: TrainedModel,
    users=("train", "user1", "user2", "user3", "user4"),
    attempts: int = 20,
    finetune_minutes: float = 5.0,
    epochs: int = 8,
    lr: float = 1e-4,
    seed: int = 7,
    scenarios=("protocol", "tasks"),
    log=lambda line: print(line, file=sys.stderr, flush=True),
    multi: TrainedModel | None = None,
    on_device: bool = False,
    guarded: bool = True,
    snap: SnapConfig | None = None,
) -> dict:
    """Success counts per column and task, mean angle errors, settings and timings. With on_device,
    each model also gets an "on band" column: the same model as the band's blob (export --on-device,
    int8), run by the firmware core on the same frames (the emulated band runs that code). guarded:
    each new user also gets a "guarded" column, fine-tuned on the same recording with a minute of it
    kept aside (model_export.guarded_finetune: stopped on that minute, refused unless it got better).
    snap: each user's "before" column also gets a "snapped" twin, its output through the pose
    snapper (pose_snap)."""
    hand = load_hand("allegro")
    worlds = task_worlds(hand)
    table, errors, guard_log = {}, {}, {}
    t0 = time.time()
    for k, user in enumerate(users):
        log(
            f"table3: [{k + 1}/{len(users)}] {user}: emulating {attempts} attempts at each task "
            f"({time.time() - t0:.0f} s so far)"
        )
        t, x, truth, scenario = attempt_session(user, attempts, seed + k)
        models = {"before": model}
        if user != "train":
            log(f"table3: [{k + 1}/{len(users)}] {user}: recording {finetune_minutes:g} min and fine-tuning")
            pool = _finetune_sessions(user, finetune_minutes, 1000 + 10 * (seed + k), scenarios)
            models["after"] = finetune(model, pool, epochs=epochs, lr=lr, seed=seed)
            if guarded:
                res = guarded_finetune(model, pool, epochs=epochs, lr=lr, seed=seed, **pose_judge(hand))
                models["guarded"] = res.model
                guard_log[user] = res.summary()
        if multi is not None and user != "train":  # the multi-user model's columns
            from .table3_new_users import new_user_columns

            cols = new_user_columns(
                user, seed + k + 100, multi, hand, worlds, attempts, emulated_session, success_rates, ATTEMPT, log
            )
            for col, (rates, err) in cols.items():
                table[col], errors[col] = rates, err
        for tag, m in models.items():
            runs = {f"{user} {tag}": m.predict}
            if on_device:
                runs[f"{user} {tag} on band"] = _on_band(m)
            for col, predict in runs.items():
                pred = predict(x)
                outputs = {col: pred}
                if snap is not None and tag == "before":  # the snapper's effect, without the fine-tunings' cost
                    outputs[f"{col} snapped"] = snap_sequence(t, pred, snap)
                for name, out in outputs.items():
                    errors[name] = float(np.abs(out - truth)[WARMUP:].mean())
                    table[name] = success_rates(score_attempts(t, out, truth, scenario.segments, hand, worlds, ATTEMPT))
                    log(
                        f"table3: {name}: error {errors[name]:.2f} deg, "
                        f"{sum(r['success'] for r in table[name].values())} successes ({time.time() - t0:.0f} s)"
                    )
        if k == 0:
            table["exact angles"] = success_rates(
                score_attempts(t, truth, truth, scenario.segments, hand, worlds, ATTEMPT)
            )
    result = {
        "table": table,
        "angle_error_deg": errors,
        "seconds": time.time() - t0,
        "settings": {
            "attempts": attempts,
            "finetune_minutes": finetune_minutes,
            "finetune_scenarios": list(scenarios),
            "epochs": epochs,
            "lr": lr,
            "seed": seed,
            "pose_tolerance_rad": POSE_TOL_RAD,
            "hand": "allegro",
            "multi_user_model": multi is not None,
            "on_device": on_device,
            "guarded": guarded,
            "snap": asdict(snap) if snap is not None else None,
        },
        "guarded_finetune": guard_log,
    }
    if on_device:
        result["on_device_gap_points"] = on_device_gaps(table)
    return result


def pose_judge(hand) -> dict:
    """guarded_finetune's judge for the tasks: the validation minute's share of frames whose robot
    pose misses the user's (percent; kept only for a gain of a point or more)."""

    def judge(m: TrainedModel, sessions: list[Session]) -> float:
        misses = [pose_miss_percent(m.predict(s.x, s.rate_hz), s.y, hand, WARMUP) for s in sessions]
        return float(np.average(misses, weights=[len(s) for s in sessions]))

    return {"judge": judge, "min_gain": 1.0}


def _on_band(model: TrainedModel):
    """frames -> the angles the band's own firmware core computes for this model's blob."""
    from hil_sim.native_model import NativeModel
    from model_export.device_blob import blob_from_model

    blob = blob_from_model(model)

    def predict(x: np.ndarray) -> np.ndarray:
        band = NativeModel(blob)
        try:
            return band.run(x)
        finally:
            band.close()

    return predict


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
    st = result.get("settings")
    if st:  # what the table is, under it: a Markdown reader sees the numbers first
        lines += [
            "",
            f"Success rate per task in simulation ({st['hand']} hand), {st['attempts']} attempts per task "
            f"and column. Gestures: joints within {st['pose_tolerance_rad']} rad of the user's pose for 1 s; "
            "grasps: object held against gravity for 2 s. `after`: fine-tuned on "
            f"{st['finetune_minutes']:g} min ({' + '.join(st['finetune_scenarios'])}) from another session, "
            f"{st['epochs']} epochs, lr {st['lr']:g}. "
            + (
                "`guarded`: the same recording, a minute of it kept aside; fine-tuning stops at the epoch that "
                "minute likes best and is refused (the base model kept) unless the share of its frames whose "
                "robot pose misses the user's fell by a point. "
                if st.get("guarded")
                else ""
            )
            + (
                "`snapped`: the base model's output through the pose snapper (teleop/pose_snap.py). "
                if st.get("snap")
                else ""
            )
            + "`exact angles`: the user's own angles, no model. "
            + (
                "`zero-shot`, `calibrated`, `fine-tuned`: the multi-user model (`make new-users`) in one "
                "donning: as it is, after glove-free calibration on the prompts, after the paper's recipe "
                "on 5 min of the protocol (teleop/table3_new_users.py). "
                if st.get("multi_user_model")
                else ""
            )
            + (
                "`on band`: the same model as the band's int8 blob (`telefmg export --on-device`), run by "
                "the firmware core on the same frames. "
                if st.get("on_device")
                else ""
            )
            + (f"Model: {result['model']}. " if result.get("model") else "")
            + "Protocol: docs/TELEOP.md; made by "
            + ("`make table3 ON_DEVICE=1`." if st.get("on_device") else "`make table3`."),
        ]
        gaps = result.get("on_device_gap_points")
        if gaps:
            lines += [
                "",
                "On the band minus on the host, success over all tasks (points): "
                + ", ".join(f"{c} {g:+.1f}" for c, g in gaps["columns"].items())
                + f"; mean {gaps['mean']:+.1f}.",
            ]
    return "\n".join(lines) + "\n"


def run_table3_for_model(
    checkpoint: str | None,
    users: tuple,
    attempts: int,
    finetune_minutes: float,
    epochs: int,
    lr: float,
    seed: int,
    new_user_model: str | None = None,
    on_device: bool = False,
) -> dict:
    """run_table3 on a model file (default: the shipped demo TCN), with the multi-user model's
    columns when new_user_model names its file and the band's own columns with on_device."""
    model = TrainedModel.load(checkpoint or shipped_checkpoint())
    multi = TrainedModel.load(new_user_model) if new_user_model else None
    return run_table3(model, users, attempts, finetune_minutes, epochs, lr, seed, multi=multi, on_device=on_device)
