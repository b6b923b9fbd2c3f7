"""Live adaptation to how the band sits today, for a model trained on per-donning standardised frames
(its ONNX metadata says `adaptation: {"kind": "donning", "seconds": 60}`, model_export/donning.py): each
cell is standardised by its mean and spread over the donning's first minute, read from the stream as
it comes (running statistics until the minute is full, then fixed), so no labels, no prompts and no
torch are needed. `make_runner` wraps such a model in `DonningAdapter` for infer, teleop and the view.

The statistics are fixed after the first minute: holding a fist later cannot move them, where a tracker
of the activity would follow the person (the failure of the tracker tried with glove-free calibration)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .runner_api import Runner
import numpy as np

from .drift_tracker import DriftTracker
from .spread import spread_floor

__all__ = ["DonningAdapter"]


class DonningAdapter:
    """A runner (`step(frame) -> angles`) whose frames are standardised by the donning's first minute."""

    def __init__(self, runner: Runner, rate_hz: float, track_drift: bool = False) -> None:
        """track_drift: after the minute, re-estimate the statistics while the wearer moves as in the
        first minute (drift_tracker.DriftTracker); off, they stay those of the first minute."""
        self.inner, self.meta = runner, runner.meta
        self.track_drift = track_drift
        self.tracker: DriftTracker | None = None
        self.seconds = float(self.meta["adaptation"]["seconds"])
        self.rate_hz = float(rate_hz)
        self.needed = max(2, int(round(self.seconds * self.rate_hz)))
        cells = int(self.meta["grid_rows"]) * int(self.meta["grid_cols"])
        self._sum = np.zeros(cells)
        self._sumsq = np.zeros(cells)
        self.frames = 0
        self.mean = np.zeros(cells, np.float32)
        self.std = np.ones(cells, np.float32)
        self.adapting_just_ended = False  # this step read the minute's last frame
        self._ref_angles: np.ndarray | None = None  # the model's angles over the minute's settled half

    @property
    def adapting(self) -> bool:
        """True while the first minute is being read: the outputs rest on part of it."""
        return self.frames < self.needed

    @property
    def warming_up(self) -> bool:
        return bool(self.inner.warming_up)

    @property
    def state(self) -> str:
        if self.adapting:
            return f"adapting: {self.frames / self.rate_hz:.0f} s of {self.seconds:.0f}"
        done = f"adapted to this donning ({self.seconds:.0f} s read)"
        if self.tracker is None:
            return done
        return (
            done + f"; tracking drift: {self.tracker.updates} s updated" + (", now" if self.tracker.gate_open else "")
        )

    def reset(self) -> None:
        """A new donning: the statistics start again."""
        self.inner.reset()
        self._sum[:] = 0
        self._sumsq[:] = 0
        self.frames = 0
        self.tracker = None

    def step(self, frame: np.ndarray) -> np.ndarray:
        u = self.model_units(np.asarray(frame, np.float64).reshape(-1))
        self.adapting_just_ended = False
        if self.adapting:
            self._sum += u
            self._sumsq += u * u
            self.frames += 1
            self.remember(u)
            mean = self._sum / self.frames
            var = np.maximum(self._sumsq / self.frames - mean * mean, 0.0)
            self.mean = mean.astype(np.float32)
            self.std = spread_floor(np.sqrt(var)).astype(np.float32)
            self.adapting_just_ended = not self.adapting
        z = (u - self.mean) / self.std
        angles = self.inner.step(self.model_input(z).astype(np.float32))
        if self.track_drift:
            self._follow(u, np.asarray(angles, np.float64).reshape(-1))
        return angles

    def _follow(self, u: np.ndarray, angles: np.ndarray) -> None:
        if self.tracker is not None:
            if self.tracker.observe(u, angles):
                self.mean = self.tracker.mean.astype(np.float32)
                self.std = self.tracker.std.astype(np.float32)
            return
        settled = self.frames - 1 - self.needed // 2
        if settled == 0:
            self._ref_angles = np.zeros((self.needed - self.needed // 2, len(angles)))
        if self._ref_angles is not None and settled >= 0:
            self._ref_angles[settled] = angles
        if self.adapting_just_ended and self._ref_angles is not None:
            self.tracker = DriftTracker(self.rate_hz, self.mean, self.std, self._ref_angles)

    # hooks for a conditioned model (donning_film.FilmAdapter); a plain donning model takes z as it is
    def model_units(self, flat: np.ndarray) -> np.ndarray:
        return flat

    def remember(self, u: np.ndarray) -> None:
        pass

    def model_input(self, z: np.ndarray) -> np.ndarray:
        return z
