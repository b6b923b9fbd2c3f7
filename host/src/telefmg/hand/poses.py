"""Hand poses shared by the glove calibration, the emulator's virtual user and the task scoring:
degrees in JOINT_NAMES order (MCP of the five fingers, thumb first, then PIP)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

import numpy as np

from .joints import JOINT_LIMITS_DEG, JOINT_NAMES

__all__ = [
    "pose",
    "MAX_DEG",
    "REST_POSE",
    "FIST",
    "GESTURES",
    "GRASPS",
    "REFERENCE_POSES",
    "PROMPTS",
    "PROMPT_REST_S",
    "PROMPT_MOVE_S",
    "PROMPT_HOLD_S",
    "PROMPT_BASELINE_S",
    "REST_PROMPT",
    "prompt_steps",
    "prompt_windows",
]

MAX_DEG = np.array([JOINT_LIMITS_DEG[n][1] for n in JOINT_NAMES])
REST_POSE = np.array([10, 12, 14, 16, 18, 8, 15, 18, 20, 22], dtype=float)  # relaxed hand on a table


def pose(mcp: Sequence[float], pip: Sequence[float]) -> np.ndarray:
    return np.array(list(mcp) + list(pip), dtype=float)


FIST = pose([50, 85, 88, 88, 88], [60, 95, 98, 98, 98])
# The paper's five gestures and five grasps: (pose, grip effort 0..1 that the forearm muscles make).
GESTURES = {
    "open_hand": (pose([0, 0, 0, 0, 0], [0, 0, 0, 0, 0]), 0.0),
    "close_hand": (FIST, 0.3),
    "index_point": (pose([50, 0, 88, 88, 88], [60, 0, 98, 98, 98]), 0.2),
    "thumbs_up": (pose([0, 85, 88, 88, 88], [0, 95, 98, 98, 98]), 0.2),
    "v_sign": (pose([50, 0, 0, 88, 88], [60, 0, 0, 98, 98]), 0.2),
}
GRASPS = {
    "ball": (pose([40, 45, 45, 45, 45], [35, 50, 50, 50, 50]), 0.5),
    "bottle": (pose([50, 55, 55, 55, 55], [50, 45, 45, 45, 45]), 0.6),  # thumb wrapped round it
    "pole": (pose([45, 75, 78, 80, 82], [55, 85, 85, 85, 85]), 0.8),
    "pinch": (pose([35, 45, 45, 20, 20], [30, 45, 45, 20, 20]), 0.35),  # tripod: thumb, index, middle
    "four_finger_lift": (pose([10, 30, 30, 30, 30], [10, 85, 88, 88, 88]), 0.7),
}
# Glove calibration's reference poses: flat hand, half closed, full range.
REFERENCE_POSES = {
    "flat": np.zeros(10),
    "half": pose([30, 45, 45, 45, 45], [40, 50, 50, 50, 50]),
    "fist": MAX_DEG.copy(),
}


def _one_finger(k: int) -> np.ndarray:
    """Finger k bent fully, the others relaxed."""
    a = REST_POSE.copy()
    a[k], a[5 + k] = MAX_DEG[k] * 0.9, MAX_DEG[5 + k] * 0.9
    return cast(np.ndarray, a)


# `telefmg calibrate` (glove-free): the prompts a new user follows, in order, after a rest of
# PROMPT_REST_S (the baseline is captured in it); each prompt is PROMPT_MOVE_S to get there, then
# PROMPT_HOLD_S held. The prompted pose is the label. The emulator's `prompts` scenario follows them.
PROMPT_REST_S, PROMPT_MOVE_S, PROMPT_HOLD_S = 6.0, 1.5, 3.5
PROMPT_BASELINE_S = 2.5  # the baseline is captured over the rest's first seconds
REST_PROMPT = "REST: lay the forearm still on your lap, hand loose"
PROMPTS = {
    "open hand: fingers straight and together": np.zeros(10),
    "fist: close your hand firmly": FIST,
    "thumb only: bend it across the palm": _one_finger(0),
    "index only: bend it fully": _one_finger(1),
    "middle only: bend it fully": _one_finger(2),
    "ring only: bend it fully": _one_finger(3),
    "little only: bend it fully": _one_finger(4),
    "pinch: thumb tip to index and middle tips": GRASPS["pinch"][0],
    "hand half closed, as round a ball": GRASPS["ball"][0],
    "relax: hand loose": REST_POSE.copy(),
}


def prompt_steps() -> list[tuple[str, float, float]]:
    """What the person is shown, in order: (text, start s, end s) from the start of the rest; the
    rest first, then each prompt (moving to it, then holding it)."""
    out, t = [(REST_PROMPT, 0.0, PROMPT_REST_S)], PROMPT_REST_S
    for k, name in enumerate(PROMPTS, 1):
        end = t + PROMPT_MOVE_S + PROMPT_HOLD_S
        out.append((f"[{k}/{len(PROMPTS)}] {name.upper()}: move now, then hold still", t, end))
        t = end
    return out


def prompt_windows(hold_fraction: tuple[float, float] = (0.3, 0.95)) -> list[tuple[str, float, float]]:
    """(prompt, start s, end s) of the part of each hold whose frames are labelled with the prompt,
    in seconds from the start of the rest."""
    out, t = [], PROMPT_REST_S
    for name in PROMPTS:
        a = t + PROMPT_MOVE_S
        out.append((name, a + hold_fraction[0] * PROMPT_HOLD_S, a + hold_fraction[1] * PROMPT_HOLD_S))
        t = a + PROMPT_HOLD_S
    return out
