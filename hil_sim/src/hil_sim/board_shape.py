"""A band of another shape than the 28-sensor one: the device a replayed recording came from (its grid,
its sensors' places, its rate limits), as the native firmware core runs it (sim_api tf_sim_create_band)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from telefmg.protocol import BAND_CHANNELS, MAX_CHANNELS, NO_BANK

__all__ = ["BoardShape"]

RATE_LIMITS = (1, 1000)  # what START takes on any board (PROTOCOL.md)


@dataclass(frozen=True)
class BoardShape:
    rows: int
    cols: int
    n_banks: int  # 0: every sensor on its own input
    places: np.ndarray  # (n, 4) uint8 by channel: bank (NO_BANK without banks), input, row, col
    rate_min: int
    rate_max: int
    rate_default: int

    @property
    def n(self) -> int:
        return len(self.places)

    @classmethod
    def of_recording(cls, band_info: dict[str, Any], n: int, rate_hz: float) -> BoardShape | None:
        """The device of a recording's band_info (a recorder's INFO, or an import's grid), None for the
        band's own 28 sensors; ValueError saying why the core cannot be that device."""
        if n == BAND_CHANNELS and band_info.get("grid_shape", [4, 7]) == [4, 7]:
            return None
        if n > MAX_CHANNELS:
            raise ValueError(f"its {n} channels are more than the firmware core's {MAX_CHANNELS}")
        rate = int(round(rate_hz))
        lo, hi = band_info.get("rate_min"), band_info.get("rate_max")
        if not (isinstance(lo, int) and isinstance(hi, int)):
            lo, hi = RATE_LIMITS
        places = _recorded_places(band_info, n)
        if places is None:  # an import: its grid of sensors, each on its own input
            rows, cols = band_info.get("grid_shape") or band_info.get("grid") or (1, n)
            ch = np.arange(n)
            places = np.stack([np.full(n, NO_BANK), ch, ch // cols, ch % cols], 1)
            n_banks = 0
        else:
            rows, cols = band_info["grid_shape"]
            banks = places[:, 0][places[:, 0] != NO_BANK]
            n_banks = int(banks.max()) + 1 if len(banks) else 0
        if rows * cols != n:
            raise ValueError(f"its grid {rows}x{cols} is not its {n} channels")
        return cls(int(rows), int(cols), n_banks, places.astype(np.uint8), int(lo), int(hi), min(max(rate, lo), hi))


def _recorded_places(band_info: dict[str, Any], n: int) -> np.ndarray | None:
    """(n, 4) places from a recorder's sensor_map, None if it has none for these n channels."""
    rows = band_info.get("sensor_map")
    if not isinstance(rows, list) or len(rows) != n or not isinstance(band_info.get("grid_shape"), list):
        return None
    try:
        return np.array([[int(s[k]) for k in ("bank", "input", "row", "col")] for s in rows])
    except (KeyError, TypeError, ValueError):
        return None
