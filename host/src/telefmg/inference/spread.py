"""How far a cell's spread may fall when frames are standardised by it: one floor for the donning
adapters, the drift tracker and the conditioning summary (a dead cell must not blow up)."""

from __future__ import annotations

from typing import cast

import numpy as np

__all__ = ["spread_floor", "SPREAD_FLOOR_SHARE"]

SPREAD_FLOOR_SHARE = 0.1  # no channel's spread counts as less than a tenth of the typical channel's


def spread_floor(std: np.ndarray) -> np.ndarray:
    """Per-channel spread for standardising, floored relative to the typical channel: a dead cell
    (spread ~0) would otherwise turn into inputs of |z| ~ 1e5 once it reads anything. Over the last
    axis: (..., channels), each leading row floored by its own typical channel."""
    std = np.asarray(std)
    if std.ndim > 1 and (std > 0).all():  # a training batch: one median per row
        typical = np.median(std, -1, keepdims=True)
        return cast(np.ndarray, np.maximum(std, np.maximum(SPREAD_FLOOR_SHARE * typical, 1e-3)))
    if std.ndim > 1:
        rows = [spread_floor(row) for row in std.reshape(-1, std.shape[-1])]
        return np.stack(rows).reshape(std.shape)
    typical = float(np.median(std[std > 0])) if (std > 0).any() else 1.0
    return cast(np.ndarray, np.maximum(std, max(SPREAD_FLOOR_SHARE * typical, 1e-3)))
