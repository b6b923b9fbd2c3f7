"""The hand the page draws: the model's angles retargeted to the robot's joints by teleop's own
`retarget` (what the sinks are sent, before teleop's safety rules), and with --sim-hand teleop's
MuJoCo hand driven by those commands in a thread of its own, its joints as they really move
(commanded vs reached)."""

from __future__ import annotations

import threading
from collections.abc import Callable

import numpy as np

from teleop.retarget import load_hand, retarget

from .hand_scene import HandScene

__all__ = ["HandView", "SIM_HZ"]

SIM_HZ = 100.0  # commands a second to the simulated hand (it steps its physics in real time between)


class HandView:
    def __init__(self, hand_name: str, simulate: bool = False) -> None:
        self.hand = load_hand(hand_name)
        self.scene = HandScene(self.hand)
        self.sim = None
        if simulate:
            from teleop.sinks.mujoco_sink import MujocoSink

            self.sim = MujocoSink(self.hand, record_hz=1e-6)  # pictures are not made here
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def commanded(self, angles: list[float] | None) -> np.ndarray:
        """The joint targets for these angles (deg); the open hand when there are none yet."""
        if angles is None:
            return self.hand.open_pose()
        return retarget(np.asarray(angles, dtype=float), self.hand)

    def pose(self, angles: list[float] | None) -> dict:
        reached = None if self.sim is None else self.sim.reached()
        return {
            "commanded": [round(float(q), 4) for q in self.commanded(angles)],
            "reached": None if reached is None else [round(float(q), 4) for q in reached],
        }

    def start(self, newest_angles: Callable[[], list[float] | None]) -> None:
        """With --sim-hand: the simulated hand follows the newest commands until close()."""
        sim = self.sim
        if sim is None:
            return

        def follow() -> None:
            while not self._stop.wait(1.0 / SIM_HZ):
                sim.send(self.commanded(newest_angles()))

        self._thread = threading.Thread(target=follow, daemon=True, name="view-sim-hand")
        self._thread.start()

    def close(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
