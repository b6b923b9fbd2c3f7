"""Natural motion for the paper's protocol: every finger, the wrist, the forearm and the arm on their
own minimum-jerk timelines, with the user's own finger couplings.

- Fingers: in the paper's order (relax, single fingers, pairs, up to all five), each move picks k
  fingers; each starts within 0.25 s of the others, takes 0.35-1.4 s, and goes to its own amplitude;
  most moves are followed by a release. The hand's angles are the voluntary flexions through the
  user's enslaving matrix (neighbours follow) and per-finger PIP/MCP ratio, plus a PIP component of
  its own (hooked or flat fingers).
- Wrist flexion/deviation and forearm rotation wander through their range; the arm moves the hand
  through a 50 x 40 x 30 cm workspace, and its acceleration (analytic, from the same minimum-jerk
  moves) reaches the band as inertia.
"""

from __future__ import annotations

from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from telefmg.hand.poses import MAX_DEG, REST_POSE

from .hand_state import HandState
from .users import User

__all__ = ["NaturalMotion"]

CALM_S = 10.0  # the relaxed lead: the arm is still while the baseline is captured
ARM_RANGE_M = np.array([0.25, 0.20, 0.15])
WRIST_SD_DEG = np.array([20.0, 10.0, 30.0])  # flexion, deviation, rotation
WRIST_LIMIT_DEG = np.array([60.0, 30.0, 80.0])


class _Track:
    """One channel: knots (time, value) joined by minimum-jerk moves, flat between moves."""

    def __init__(self, value: float) -> None:
        self.t, self.v = [0.0], [value]

    def move(self, start: float, end: float, value: float) -> None:
        if start > self.t[-1]:
            self.t.append(start)
            self.v.append(self.v[-1])
        self.t.append(max(end, self.t[-1] + 1e-3))
        self.v.append(value)

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array(self.t), np.array(self.v)


def _sample(knots: tuple[np.ndarray, np.ndarray], t: np.ndarray, derivative: int = 0) -> np.ndarray:
    times, values = knots
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    t0, t1 = times[i], times[i + 1]
    span = np.maximum(t1 - t0, 1e-9)
    s = np.clip((t - t0) / span, 0.0, 1.0)
    d = values[i + 1] - values[i]
    if derivative == 0:
        return cast(np.ndarray, values[i] + d * (10 * s**3 - 15 * s**4 + 6 * s**5))
    inside = (t >= t0) & (t <= t1)
    return np.where(inside, d / span**2 * (60 * s - 180 * s**2 + 120 * s**3), 0.0)


class NaturalMotion:
    def __init__(self, minutes: float, seed: int, user: User, arm_motion: bool = True) -> None:
        rng = np.random.default_rng(seed)
        anatomy = user.anatomy
        self.enslave = np.eye(5) + anatomy["enslave"]
        self.pip_ratio = anatomy["pip_per_mcp"]
        total = minutes * 60.0
        calm = min(CALM_S, max(5.0, total * 0.2), total)  # the baseline (2 s in, 2.5 s long) sees no motion
        self.fingers = [_Track(rng.uniform(0, 0.05)) for _ in range(5)]
        self.pip_extra = [_Track(0.0) for _ in range(5)]
        self.segments: list[tuple[float, float, str]] = [(0.0, calm, "relax")]
        per = max((total - calm) / 5.0, 2.0)
        for k in range(1, 6):
            start = calm + (k - 1) * per
            self._fingers(rng, k, start, min(start + per, total))
            self.segments.append((start, min(start + per, total), f"fingers_{k}"))
        self.arm = [_Track(0.0) for _ in range(6)]  # wrist flex, dev, rotation; arm x, y, z
        if arm_motion:
            self._arm(rng, calm, total)
        self.duration_s = total
        self._knots = [tr.arrays() for tr in self.fingers + self.pip_extra + self.arm]

    def _fingers(self, rng: np.random.Generator, k: int, start: float, end: float) -> None:
        t = start
        while t < end - 0.5:
            chosen = set(rng.choice(5, size=k, replace=False).tolist())
            release = rng.random() < 0.6
            ends = []
            for f in range(5):
                if f in chosen:
                    target = rng.uniform(0.2, 1.0)
                elif release or rng.random() < 0.5:
                    target = rng.uniform(0.0, 0.08)
                else:
                    continue  # keeps where it is
                t0 = t + rng.uniform(0, 0.25)
                t1 = t0 + rng.uniform(0.35, 1.4)
                self.fingers[f].move(t0, t1, target)
                self.pip_extra[f].move(t0, t1, rng.normal(0, 12.0) if f in chosen else 0.0)
                ends.append(t1)
            t = max(ends, default=t + 0.5) + rng.uniform(0.0, 0.8)
            if release:
                for f in range(5):
                    t0 = t + rng.uniform(0, 0.2)
                    t1 = t0 + rng.uniform(0.35, 1.0)
                    self.fingers[f].move(t0, t1, rng.uniform(0.0, 0.08))
                    self.pip_extra[f].move(t0, t1, 0.0)
                    ends.append(t1)
                t = max(ends) + rng.uniform(0.0, 0.6)

    def _arm(self, rng: np.random.Generator, start: float, end: float) -> None:
        for j in range(3):
            t = start
            while t < end:
                dur = rng.uniform(1.0, 4.0)
                target = float(np.clip(rng.normal(0, WRIST_SD_DEG[j]), -WRIST_LIMIT_DEG[j], WRIST_LIMIT_DEG[j]))
                self.arm[j].move(t, t + dur, target)
                t += dur + rng.uniform(0.0, 1.5)
        for j in range(3):
            t = start
            while t < end:
                dur = rng.uniform(0.6, 2.0)
                self.arm[3 + j].move(t, t + dur, float(rng.uniform(-1, 1) * ARM_RANGE_M[j]))
                t += dur + rng.uniform(0.0, 2.0)

    def sample(self, t: ArrayLike) -> HandState:
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration_s)
        x = np.stack([_sample(k, t) for k in self._knots], axis=1)
        flex = np.clip(x[:, :5] @ self.enslave.T, 0.0, 1.0)
        mcp = REST_POSE[:5] + flex * (MAX_DEG[:5] - REST_POSE[:5])
        pip = REST_POSE[5:] + flex * self.pip_ratio * (MAX_DEG[5:] - REST_POSE[5:]) + x[:, 5:10]
        angles = np.clip(np.concatenate([mcp, pip], axis=1), 0.0, MAX_DEG)
        acc = np.stack([_sample(k, t, derivative=2) for k in self._knots[13:16]], axis=1)
        return HandState(t, angles, x[:, 10:12], x[:, 12], 0.1 * flex.mean(1), acc)

    def segment_at(self, t: float) -> str:
        for a, b, name in self.segments:
            if a <= t < b:
                return name
        return self.segments[-1][2]
