"""Gesture-aware output (`teleop --snap`): named poses the person makes on purpose - the paper's five
gestures and five grasps - are recognised from the continuous predicted angles and, once recognised
with confidence, sent as the named pose itself; anything else goes through as predicted.

A frame's distance to a pose is the mean absolute difference over the ten joints, in degrees (the
same family of measure as the task's 0.3 rad tolerance). A pose is entered when it is the nearest,
within ENTER_DEG, nearer than the runner-up by MARGIN_DEG, for DWELL_S in a row; it is left as soon as
the prediction is more than EXIT_DEG from it (EXIT_DEG > ENTER_DEG: hysteresis, so a pose does not
flicker at its edge). Entering and leaving blend over BLEND_S, so the hand never jumps (the safety
layer limits its speed too). The thresholds are chosen on validation users and seeds of Table III,
never on the scored ones (research/snap_select.py); a change of them is a change of the product."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.hand.poses import GESTURES, GRASPS

__all__ = ["SnapConfig", "PoseSnapper", "named_poses", "snap_sequence"]


POSE_SETS = {"gestures": GESTURES, "grasps": GRASPS, "tasks": {**GESTURES, **GRASPS}}


def named_poses(which: str = "tasks") -> dict[str, np.ndarray]:
    """The poses a snapper knows: "gestures" (the five), "grasps" (the five), "tasks" (all ten)."""
    table = POSE_SETS[which]
    return {name: np.asarray(angles, dtype=float) for name, (angles, _) in table.items()}


@dataclass(frozen=True)
class SnapConfig:
    enter_deg: float = 20.0
    exit_deg: float = 30.0
    margin_deg: float = 4.0
    dwell_s: float = 0.25
    blend_s: float = 0.15
    poses: str = "tasks"

    def check(self) -> None:
        problems = []
        if not 0 < self.enter_deg <= self.exit_deg:
            problems.append(f"enter_deg {self.enter_deg} must be > 0 and <= exit_deg {self.exit_deg} (hysteresis)")
        if min(self.margin_deg, self.dwell_s, self.blend_s) < 0:
            problems.append("margin_deg, dwell_s and blend_s must not be negative")
        if self.poses not in POSE_SETS:
            problems.append(f"poses {self.poses!r} is none of {', '.join(POSE_SETS)}")
        if problems:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "pose snap settings: " + "; ".join(problems))


class PoseSnapper:
    """update(t, angles) -> the angles to send: the named pose while one is held, else the prediction."""

    def __init__(self, cfg: SnapConfig | None = None) -> None:
        self.cfg = cfg or SnapConfig()
        self.cfg.check()
        poses = named_poses(self.cfg.poses)
        self.names = list(poses)
        self._poses = np.stack([poses[n] for n in self.names])
        self.current: str | None = None  # the pose held now
        self._candidate: str | None = None
        self._since = 0.0
        self._weight = 0.0  # 0: the prediction, 1: the named pose
        self._last_t: float | None = None
        self._blend_pose = np.zeros(self._poses.shape[1])
        self._blend_name: str | None = None

    @property
    def weight(self) -> float:
        """The named pose's share of the output now: 0 the prediction, 1 the pose."""
        return self._weight

    def reset(self) -> None:
        self.current, self._candidate, self._weight, self._last_t = None, None, 0.0, None
        self._blend_name = None

    def distances(self, angles: np.ndarray) -> np.ndarray:
        return np.asarray(np.abs(self._poses - np.asarray(angles, dtype=float)).mean(1))

    def update(self, t: float, angles: np.ndarray) -> np.ndarray:
        cfg = self.cfg
        dt = 0.0 if self._last_t is None else max(t - self._last_t, 0.0)
        self._last_t = t
        d = self.distances(angles)
        if self.current is not None and d[self.names.index(self.current)] > cfg.exit_deg:
            self.current = None
        if self.current is None:
            order = np.argsort(d)
            best = self.names[int(order[0])]
            confident = d[order[0]] < cfg.enter_deg and d[order[1]] - d[order[0]] >= cfg.margin_deg
            if not confident:
                self._candidate = None
            elif best != self._candidate:
                self._candidate, self._since = best, t
            elif t - self._since >= cfg.dwell_s and (self._weight == 0.0 or best == self._blend_name):
                self.current = best  # a new pose only once the last has blended out: no jump between them
        if self.current is not None:
            self._blend_name = self.current
            self._blend_pose = self._poses[self.names.index(self.current)]
        step = dt / cfg.blend_s if cfg.blend_s > 0 else 1.0
        self._weight = min(1.0, self._weight + step) if self.current is not None else max(0.0, self._weight - step)
        if self._weight <= 0.0:
            return np.asarray(angles, dtype=float)
        return np.asarray((1 - self._weight) * np.asarray(angles, dtype=float) + self._weight * self._blend_pose)


def snap_sequence(t: np.ndarray, angles: np.ndarray, cfg: SnapConfig | None = None) -> np.ndarray:
    """A whole run of predictions (T, 10) through one snapper, as live: what the hand is sent."""
    snapper = PoseSnapper(cfg)
    return np.stack([snapper.update(float(ti), a) for ti, a in zip(t, angles)])
