"""Virtual glove: flex sensors on the MCP joints, potentiometers on the PIP joints, as a labeller
with the errors a real one has (strengths in realism.py, sources in hil_sim/README.md).

  slip     the glove's sensors see k_j theta + o_j, k_j ~ N(1, transmission sd), o_j ~ N(0, 2 deg),
           drawn each time it is put on
  flex     R = 25 kOhm (1 + 1.6 (theta/90)^p_j) over 47 kOhm, p_j = 1.4 x lognormal(0, curve sd): the
           host's nominal calibration assumes 1.4, so part of the curve stays uncorrected;
           hysteresis as a backlash of the flex hysteresis width
  pot      V = 3.3 (0.1 + 0.8 theta/110 + 0.03 sin(pi theta/110)) behind a backlash (coupling play)
  delay    first-order lag, 20 ms (the sensors' fabric and the glove's filter); 2 mV noise
"""

from __future__ import annotations

from typing import cast

import numpy as np

from telefmg.hand.glove import flex_fraction, pot_fraction

from .hand_state import HandState
from .realism import Realism

__all__ = ["Glove", "flex_volts", "pot_volts", "LAG_S"]

VCC = 3.3
LAG_S = 0.020


def flex_volts(theta: np.ndarray, exponent: float | np.ndarray = 1.4) -> np.ndarray:
    return cast(np.ndarray, VCC * flex_fraction(theta, exponent))


def pot_volts(theta: np.ndarray) -> np.ndarray:
    return cast(np.ndarray, VCC * pot_fraction(theta))


class Glove:
    def __init__(self, seed: int = 0, noise_v: float = 0.002, realism: Realism | None = None) -> None:
        r = realism or Realism.at()
        self._rng = np.random.default_rng(seed + 7919)
        self.offset_deg = self._rng.normal(0, 2.0, 10)
        self.transmission = self._rng.normal(1.0, r.glove_transmission_sd, 10) if r.glove_transmission_sd else 1.0
        self.flex_exponent = 1.4 * np.random.default_rng(4321).lognormal(0, r.flex_curve_sd, 5)  # the glove's parts
        self.play = np.concatenate([np.full(5, r.flex_hysteresis_deg), np.full(5, r.glove_play_deg)])
        self.noise_v = noise_v
        self._seen: np.ndarray | None = None  # the sensors' angle behind play and lag
        self._t: float | None = None

    def sensed_angles(self, h: HandState) -> np.ndarray:
        """(T, 10) the angles the glove's sensors turn through, before their curves."""
        x = h.angles * self.transmission + self.offset_deg
        if self._seen is None:
            self._seen = x[0].copy()
        first = h.t[0] - 0.025 if self._t is None else self._t
        k = 1 - np.exp(-np.maximum(np.diff(np.concatenate([[first], h.t])), 0.0) / LAG_S)
        out = np.empty_like(x)
        y, half = self._seen, self.play / 2
        for i in range(len(x)):
            target = np.clip(y, x[i] - half, x[i] + half)  # backlash: moves only once the play is taken up
            y = y + k[i] * (target - y)
            out[i] = y
        self._seen, self._t = y, float(h.t[-1])
        return cast(np.ndarray, out)

    def sensor_volts(self, h: HandState) -> tuple[np.ndarray, np.ndarray]:
        theta = self.sensed_angles(h)
        v = np.concatenate([flex_volts(theta[:, :5], self.flex_exponent), pot_volts(theta[:, 5:])], axis=1)
        v = v + self._rng.normal(0, self.noise_v, v.shape)
        return np.clip(v, 0, VCC), np.full(v.shape, 0.5)
