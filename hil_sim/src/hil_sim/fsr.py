"""FSR-400 elements: force (N) -> resistance (Ohm), with the data sheet's non-idealities.

  curve      R = 10 kOhm / (g_part g_don F_eff)^0.9 x exp(F_on / F), at most 10 MOhm: near and below the
             part's turn-on force F_on the resistance climbs steeply toward open
  creep      F_eff = F (1 + c sum_k lag(F, 10^k s) / F), k = 0..3: under a held load the resistance
             falls by about c x 0.9 per decade of time (data sheet: < 5 % per log10(time))
  hysteresis conductance x (1 + h); h moves toward H/(1-H) while the force falls and toward 0 while
             it rises, at a rate set by the relative force change (data sheet: +10 % (R+ - R-)/R+)
  temperature conductance x (1 + k_T dT(t)), dT = warming (1 - exp(-t / 10 min))
State carries across calls, so consecutive chunks of one session are one continuous signal.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from .realism import Realism

__all__ = ["FsrArray", "R_OPEN", "resistance_nominal"]

R_OPEN = 10e6
R_1N, EXPONENT = 10e3, 0.9
CREEP_TAUS_S = np.array([1.0, 10.0, 100.0, 1000.0])  # one lag per decade: a log-time creep
HYST_RATE = 8.0  # per unit relative force change: the loop saturates within about a quarter of a swing
WARMING_TAU_S = 600.0
DONNED_BEFORE_S = 30.0  # the band was put on (and began to creep) about this long before the session starts


def resistance_nominal(force_n: np.ndarray) -> np.ndarray:
    return cast(np.ndarray, np.minimum(R_1N / np.maximum(force_n, 1e-3) ** EXPONENT, R_OPEN))


class FsrArray:
    def __init__(self, n: int, realism: Realism, part_seed: int, session_rng: np.random.Generator) -> None:
        r = realism
        parts = np.random.default_rng(part_seed)  # the band's own parts: the same every session
        self.part_gain = parts.lognormal(0, r.fsr_part_spread, n) if r.fsr_part_spread else np.ones(n)
        self.turn_on = parts.uniform(0.5, 1.0, n) * r.fsr_turn_on_n
        self.don_gain = session_rng.lognormal(0, r.fsr_repeatability, n) if r.fsr_repeatability else np.ones(n)
        self.creep = r.fsr_creep_per_decade / EXPONENT
        self.hyst_max = (1 - r.fsr_hysteresis) ** (-1 / EXPONENT) - 1  # so that (R+ - R-)/R+ = H
        self.temp_gain = r.fsr_temp_per_k * r.skin_warming_k
        self._lags = np.zeros((len(CREEP_TAUS_S), n))
        self._h = np.zeros(n)
        self._prev: np.ndarray | None = None
        self._t: float | None = None

    def resistance(self, force_n: np.ndarray, t: np.ndarray) -> np.ndarray:
        """(T, n) force at times t (s) -> (T, n) resistance."""
        f = np.maximum(force_n, 0.0)
        t_prev = t[0] - (t[1] - t[0] if len(t) > 1 else 0.025) if self._t is None else self._t
        dts = np.maximum(np.diff(np.concatenate([[t_prev], t])), 0.0)
        if self._prev is None:
            self._prev = f[0].copy()
            self._lags = f[0][None, :] * (1 - np.exp(-DONNED_BEFORE_S / CREEP_TAUS_S))[:, None]
        k_creep = 1 - np.exp(-dts[:, None] / CREEP_TAUS_S[None, :])  # (T, K)
        out = np.empty_like(f)
        lags, h, prev = self._lags, self._h, self._prev
        for i in range(len(t)):
            fi = f[i]
            if self.creep:
                lags += k_creep[i][:, None] * (fi[None, :] - lags)
                fi = fi + self.creep * lags.sum(0)
            if self.hyst_max:
                rel = (f[i] - prev) / np.maximum(np.maximum(f[i], prev), 0.05)
                step = np.minimum(HYST_RATE * np.abs(rel), 1.0)
                h = h + step * (np.where(rel < 0, self.hyst_max, 0.0) - h)
            prev = f[i]
            out[i] = fi * (1 + h)
        self._lags, self._h, self._prev, self._t = lags, h, prev, float(t[-1])
        warming = 1 + self.temp_gain * (1 - np.exp(-t / WARMING_TAU_S))
        g = out * (self.part_gain * self.don_gain)[None, :] * warming[:, None]
        r = R_1N / np.maximum(g, 1e-3) ** EXPONENT
        # below its turn-on force the part's resistance climbs steeply (continuously) to open
        r = r * np.exp(np.minimum(self.turn_on[None, :] / np.maximum(f, 1e-4), 50.0))
        return cast(np.ndarray, np.minimum(r, R_OPEN))
