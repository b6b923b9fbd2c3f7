"""Scores task attempts (the paper's Table III) from a run of joint-angle predictions: gestures by
pose, grasps by physics (taskworld). Used by `telefmg table3` and `telefmg demo`.

Segments are (start s, end s, task name) on the same clock as `t`; a grasp segment follows the
`timing` of hil_sim's `attempts` scenario (pre-shape, close, hold)."""

from __future__ import annotations

import numpy as np

from .retarget import HandConfig, retarget
from .safety import SafetyFilter

__all__ = ["score_attempts", "commands", "pose_miss_percent", "POSE_TOL_RAD", "POSE_OK_S"]

POSE_TOL_RAD, POSE_OK_S = 0.3, 1.0


def commands(t: np.ndarray, angles: np.ndarray, hand: HandConfig) -> np.ndarray:
    """Angles (deg) -> what teleoperation would send: retargeted, through the safety rules."""
    safety = SafetyFilter(hand)
    return np.array([safety.update(ti, retarget(a, hand)) for ti, a in zip(t, angles)])


def pose_miss_percent(angles: np.ndarray, truth: np.ndarray, hand: HandConfig, skip: int = 0) -> float:
    """Share of frames (%) whose retargeted pose is POSE_TOL_RAD or more (mean absolute) from the
    user's own retargeted: the gesture rule, frame by frame, without the physics."""
    q = np.array([retarget(a, hand) for a in angles[skip:]])
    goal = np.array([retarget(a, hand) for a in truth[skip:]])
    return float(100.0 * (np.abs(q - goal).mean(1) >= POSE_TOL_RAD).mean()) if len(q) else 0.0


def score_attempts(
    t: np.ndarray,
    angles: np.ndarray,
    truth: np.ndarray,
    segments,
    hand: HandConfig,
    worlds: dict,
    timing: dict,
    record: dict | None = None,
    preshaped=frozenset(),
) -> dict[str, list[bool]]:
    """Per task, one bool per attempt. angles: (T, 10) deg driving the hand; truth: the user's own.
    worlds: {None: hand-only GraspWorld, grasp name: GraspWorld}; other segment names are scored by
    pose (`preshaped` names among them open the hand first, like grasps: a hand with no grasp world).
    record, if given, collects per task the simulated states (qpos) of each attempt for pictures."""
    q = commands(t, angles, hand)
    rate = 1.0 / float(np.median(np.diff(t)))
    out: dict[str, list[bool]] = {}
    for a, b, name in segments:
        if name == "relax" or a < t[0] or a >= t[-1]:
            continue  # not (wholly) in this run: no attempt to score
        states: list | None = [] if record is not None else None
        if name in worlds:
            pre = timing["preshape_move_s"] + timing["preshape_hold_s"]
            release = a + pre + timing["close_s"] + 0.4
            sel = (t >= a - 0.2) & (t <= b)
            ok = worlds[name].attempt(t[sel], q[sel], (a + 0.1, a + pre - 0.1), release, record=states)["held"]
        else:
            if name in preshaped:
                a += timing["preshape_move_s"] + timing["preshape_hold_s"]
            hold_start, hold_end = a + timing["close_s"], a + timing["close_s"] + timing["hold_s"]
            sel = (t >= a - 0.2) & (t <= hold_end)
            joints = worlds[None].track(t[sel], q[sel], record=states)
            ts = t[sel]
            win = (ts >= hold_start + 0.3) & (ts <= hold_end - 0.2)
            ok = False
            if win.any():  # the run may end before the hold does
                goal = retarget(truth[sel][win].mean(0), hand)
                within = np.abs(joints[win] - goal).mean(1) < POSE_TOL_RAD
                ok = bool(within.sum() / rate >= POSE_OK_S)
        out.setdefault(name, []).append(ok)
        if record is not None:
            record.setdefault(name, []).append(states)
    return out
