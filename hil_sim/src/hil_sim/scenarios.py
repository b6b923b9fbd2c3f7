"""Motion scenarios, sampled at any times. `protocol` is natural motion (motion.py: every finger, the
wrist and the arm on their own timelines, the user's couplings); the others are hand-state keyframes
joined by minimum-jerk transitions, for tests and tasks that need exact poses (`keyframed` is the
protocol's order as keyframes).

Hand state: 10 joint angles (deg; MCP x5 then PIP x5, thumb first), wrist flexion and deviation (deg),
forearm rotation (deg, + = pronation) and grip force (0..1).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from telefmg.hand.minjerk import min_jerk_path
from telefmg.hand.poses import (
    GESTURES,
    GRASPS,
    MAX_DEG,
    PROMPT_HOLD_S,
    PROMPT_MOVE_S,
    PROMPT_REST_S,
    PROMPTS,
    REST_POSE,
)

from .hand_state import HandState, Motion
from .motion import NaturalMotion
from .sequence import Sequenced
from .users import User, get_user

__all__ = [
    "HandState",
    "Scenario",
    "SCENARIOS",
    "GESTURES",
    "GRASPS",
    "make_scenario",
    "REST_POSE",
    "ATTEMPT",
    "attempts_round_s",
]

N_STATE = 14  # 10 angles, wrist flex, wrist dev, rotation, grip


class Scenario:
    """Keyframes (time, state) with named segments; sample() interpolates with minimum jerk."""

    def __init__(self, times: np.ndarray, states: np.ndarray, segments: list[tuple[float, float, str]]):
        self.times, self.states, self.segments = times, states, segments

    @property
    def duration_s(self) -> float:
        return float(self.times[-1])

    def sample(self, t: ArrayLike) -> HandState:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.times[-1])
        x = min_jerk_path(self.times, self.states, t)
        return HandState(t, x[:, :10], x[:, 10:12], x[:, 12], np.clip(x[:, 13], 0, 1))

    def segment_at(self, t: float) -> str:
        for a, b, name in self.segments:
            if a <= t < b:
                return name
        return self.segments[-1][2] if self.segments else ""


class _Builder:
    def __init__(self, rng: np.random.Generator, arm_motion: bool) -> None:
        self.rng, self.arm_motion = rng, arm_motion
        self.times: list[float] = [0.0]
        self.states: list[np.ndarray] = [self._state(REST_POSE, 0.0, calm=True)]
        self.segments: list[tuple[float, float, str]] = []

    def _state(self, angles: np.ndarray, grip: float, calm: bool = False) -> np.ndarray:
        arm = np.zeros(3) if calm or not self.arm_motion else self.rng.normal(0, [15, 8, 25])
        return np.concatenate([np.clip(angles, 0, MAX_DEG), arm, [grip]])

    def hold(self, angles: np.ndarray, grip: float, move_s: float, hold_s: float, calm: bool = False) -> None:
        st = self._state(angles, grip, calm)
        self.times += [self.times[-1] + move_s, self.times[-1] + move_s + hold_s]
        self.states += [st, st]

    def segment(self, name: str, fn: Callable[[], None]) -> None:
        start = self.times[-1]
        fn()
        self.segments.append((start, self.times[-1], name))

    def relax(self, seconds: float) -> None:
        self.segment("relax", lambda: self.hold(REST_POSE, 0.0, 1.0, seconds - 1.0, calm=True))

    def fingers(self, k: int, seconds: float) -> None:
        def run() -> None:
            end = self.times[-1] + seconds
            while self.times[-1] < end:
                chosen = self.rng.choice(5, size=k, replace=False)
                amp = self.rng.uniform(0.2, 1.0)
                target = REST_POSE.copy()
                for f in chosen:
                    mcp = amp * MAX_DEG[f] * self.rng.uniform(0.7, 1.0)
                    target[f] = mcp
                    target[5 + f] = min(MAX_DEG[5 + f], mcp * self.rng.uniform(0.6, 1.3))
                move = self.rng.uniform(0.4, 1.2)
                self.hold(target, 0.1 * amp, move, self.rng.uniform(0.1, 0.6))
                self.hold(REST_POSE * self.rng.uniform(0.3, 1.2), 0.0, move, self.rng.uniform(0.1, 0.5))

        self.segment(f"fingers_{k}", run)

    def poses(self, table: dict[str, Any], names: Sequence[str], repeats: int) -> None:
        for _ in range(repeats):
            for name in names:
                angles, grip = table[name]
                jitter = self.rng.normal(0, 4, 10)

                def perform(a: np.ndarray = angles + jitter, g: float = grip) -> None:
                    self.hold(a, g, self.rng.uniform(0.6, 1.0), self.rng.uniform(2.0, 3.0))
                    self.hold(REST_POSE, 0.0, 0.8, 0.7)

                self.segment(name, perform)

    def attempts(self, repeats: int) -> None:
        """Table III: each task `repeats` times. A grasp opens the hand first (the pre-shape while
        the arm brings it over the object), then closes; every segment starts at its first move."""
        open_hand = GESTURES["open_hand"][0]
        for _ in range(repeats):
            for name, (angles, grip) in {**GESTURES, **GRASPS}.items():
                goal = angles + self.rng.normal(0, 4, 10)

                def run(goal: np.ndarray = goal, grip: float = grip, grasp: bool = name in GRASPS) -> None:
                    if grasp:
                        self.hold(open_hand, 0.0, ATTEMPT["preshape_move_s"], ATTEMPT["preshape_hold_s"])
                    self.hold(goal, grip, ATTEMPT["close_s"], ATTEMPT["hold_s"])
                    self.hold(REST_POSE, 0.0, 0.8, RETURN_S - 0.8)

                self.segment(name, run)

    def build(self) -> Scenario:
        return Scenario(np.array(self.times), np.array(self.states), self.segments)


def _protocol(b: _Builder, minutes: float) -> None:
    """The paper's collection order: relax, single fingers, then pairs, up to all five, arm moving;
    long runs repeat it in rounds of about ten minutes."""
    total = minutes * 60.0
    while b.times[-1] < total - 1.0:
        left = total - b.times[-1]
        round_s = left if left < 900 else 600.0
        b.relax(min(10.0, round_s * 0.1))
        per = max((round_s - min(10.0, round_s * 0.1)) / 5.0, 2.0)
        for k in range(1, 6):
            b.fingers(k, per)


SCENARIOS = (
    "protocol",
    "keyframed",
    "relax",
    "single",
    "pairs",
    "all",
    "gestures",
    "grasps",
    "tasks",
    "attempts",
    "calibration",
    "prompts",
    "prompted_protocol",
    "prompted_attempts",
    "selftest",
)
PROMPTED_POOL_MIN = 5.0  # prompted_attempts: minutes of the protocol between the prompts and the attempts
# The `attempts` timeline (s from a segment's start), shared with the task evaluation.
ATTEMPT = {"preshape_move_s": 0.5, "preshape_hold_s": 0.5, "close_s": 0.8, "hold_s": 3.4}
RETURN_S = 2.0  # back to rest (0.8 s) and a pause (1.2 s) after each attempt


def attempts_round_s() -> float:
    """Seconds for one attempt at each of the ten tasks."""
    a = ATTEMPT["close_s"] + ATTEMPT["hold_s"] + RETURN_S
    return len(GESTURES) * a + len(GRASPS) * (a + ATTEMPT["preshape_move_s"] + ATTEMPT["preshape_hold_s"])


# The glove-calibrate timeline (telefmg/cli_record.py): 2 s lead, then per pose 1 s move + 4 s hold.
CALIBRATION_POSES = (
    np.zeros(10),
    np.array([30, 45, 45, 45, 45, 40, 50, 50, 50, 50], float),
    np.array([60, 90, 90, 90, 90, 80, 100, 100, 100, 100], float),
)


def make_scenario(
    name: str = "protocol", minutes: float = 10.0, seed: int = 0, arm_motion: bool = True, user: User | None = None
) -> Motion:
    if name not in SCENARIOS:
        from telefmg.errors import ErrorCode, TeleFMGError

        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}")
    if name == "protocol":
        return NaturalMotion(minutes, seed, user or get_user("train"), arm_motion)
    if name == "prompted_protocol":  # calibrate's prompts at the start of the donning, then the protocol
        prompts = make_scenario("prompts", 0.0, seed, arm_motion)
        rest = max(minutes - prompts.duration_s / 60.0, 0.5)
        return Sequenced(prompts, NaturalMotion(rest, seed, user or get_user("train"), arm_motion))
    if name == "prompted_attempts":  # Table III's new users: prompts, 5 min of the protocol, the attempts
        head = make_scenario("prompted_protocol", PROMPTED_POOL_MIN + 56.0 / 60.0, seed, arm_motion, user)
        rest = max(minutes - head.duration_s / 60.0, attempts_round_s() / 60.0)
        return Sequenced(head, make_scenario("attempts", rest, seed, arm_motion, user))
    if name == "selftest":  # a person who follows telefmg selftest's prompts
        from .selftest_person import SelftestPerson

        return SelftestPerson(minutes, seed)
    b = _Builder(np.random.default_rng(seed), arm_motion)
    total = minutes * 60.0
    if name == "keyframed":
        _protocol(b, minutes)
    elif name == "calibration":
        b.segment("relax", lambda: b.hold(REST_POSE, 0.0, 0.5, 1.5, calm=True))
        while b.times[-1] < total:
            for k, angles in enumerate(CALIBRATION_POSES):
                b.segment(f"calibration_{k}", partial(b.hold, angles, 0.0, 1.0, 4.0, calm=True))
    elif name == "prompts":  # `telefmg calibrate`'s timeline, then relaxed until `minutes` is up
        b.relax(PROMPT_REST_S)
        for prompt, angles in PROMPTS.items():
            # a person's version of a spoken pose: off the canonical one by a few degrees per joint
            performed = angles + b.rng.normal(0, 6, 10)
            grip = 0.3 if "fist" in prompt else 0.1
            b.segment(prompt, partial(b.hold, performed, grip, PROMPT_MOVE_S, PROMPT_HOLD_S))
        if total > b.times[-1] + 1.0:
            b.relax(total - b.times[-1])
    elif name == "attempts":  # `minutes` sets how many rounds of all ten tasks
        b.relax(min(8.0, total * 0.2))
        b.attempts(max(1, int((total - b.times[-1] + 1e-6) // attempts_round_s())))
    elif name == "relax":
        b.relax(total)
    elif name in ("single", "pairs", "all"):
        b.relax(min(10.0, total * 0.2))
        b.fingers({"single": 1, "pairs": 2, "all": 5}[name], total - b.times[-1])
    else:
        b.relax(min(8.0, total * 0.2))
        table = {"gestures": GESTURES, "grasps": GRASPS, "tasks": {**GESTURES, **GRASPS}}[name]
        per_round = len(table) * 5.0
        b.poses(table, list(table), max(1, int((total - b.times[-1]) // per_round)))
    return b.build()
