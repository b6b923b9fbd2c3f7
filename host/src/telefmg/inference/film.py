"""Donning conditioning (FiLM on the inputs): a summary of the donning's first minute of unlabeled
frames - each cell's level and spread, the shape of its distribution, how neighbouring cells move
together - is mapped by a small network, trained across the training donnings, to one gain and one
offset per cell applied after the first-minute standardisation. So the model learns how to read the
band as it sits today, and may keep absolute levels that a plain standardisation takes away.

This module is numpy only: the summary is computed here for training (model_export/conditioning.py)
and live alike, and the conditioner's weights travel in the ONNX metadata, so the host needs no torch."""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

if TYPE_CHECKING:
    from .runner_api import Runner
from typing import Any

import numpy as np

from .donning import DonningAdapter
from .spread import spread_floor

__all__ = ["SUMMARY_QUANTILES", "donning_summary", "summary_size", "film_affine", "FilmAdapter", "LOG_GAIN_BOUND"]

SUMMARY_QUANTILES = (0.1, 0.5, 0.9)
LOG_GAIN_BOUND = 0.5  # a cell's gain stays within exp(+-0.5): the conditioner adjusts, it cannot erase a cell
OFFSET_BOUND = 1.0  # in standardised units


def summary_size(rows: int, cols: int) -> int:
    cells = rows * cols
    return (2 + len(SUMMARY_QUANTILES)) * cells + rows * (cols - 1) + (rows - 1) * cols


def first_minute_moments(u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(..., M, cells) normalised frames -> each cell's mean and floored spread over them."""
    u = _as_float(u)
    return u.mean(-2), spread_floor(u.std(-2))


def _as_float(u: np.ndarray) -> np.ndarray:
    """float32 stays (a training batch: half the memory traffic), anything else becomes float64."""
    u = np.asarray(u)
    return u if u.dtype == np.float32 else u.astype(np.float64)


def _quantiles(z: np.ndarray) -> np.ndarray:
    """(..., M, cells) -> (..., q, cells), linear between order statistics as numpy's default (sorted
    along a contiguous axis: three times faster than np.quantile on a training batch)."""
    ordered = np.sort(np.ascontiguousarray(np.swapaxes(z, -1, -2)), axis=-1)  # (..., cells, M)
    pos = np.asarray(SUMMARY_QUANTILES) * (ordered.shape[-1] - 1)
    lo = np.floor(pos).astype(int)
    hi = np.minimum(lo + 1, ordered.shape[-1] - 1)
    picked = ordered[..., lo] * (1 - (pos - lo)) + ordered[..., hi] * (pos - lo)  # (..., cells, q)
    return cast(np.ndarray, np.swapaxes(picked, -1, -2))


def donning_summary(
    u: np.ndarray, rows: int, cols: int, moments: tuple[np.ndarray, np.ndarray] | None = None
) -> np.ndarray:
    """(..., M, cells) normalised frames of a donning's first minute -> (..., summary_size) features:
    per cell the mean and log spread (absolute levels), the quantiles of its standardised reading
    (the shape), and the correlation of each pair of neighbours in a row and in a column. `moments`:
    first_minute_moments(u) where the caller has them already."""
    u = _as_float(u)
    mean, std = moments if moments is not None else first_minute_moments(u)
    z = (u - mean[..., None, :]) / std[..., None, :]
    quant = _quantiles(z)
    unit = z / np.maximum(z.std(-2, keepdims=True), 1e-6)  # a dead cell stays 0: no correlation
    grid = unit.reshape(*unit.shape[:-1], rows, cols)
    across = (grid[..., 1:] * grid[..., :-1]).mean(-3)  # (..., rows, cols - 1)
    down = (grid[..., 1:, :] * grid[..., :-1, :]).mean(-3)  # (..., rows - 1, cols)
    lead = u.shape[:-2]
    parts = [mean, np.log(std), quant.reshape(*lead, -1), across.reshape(*lead, -1), down.reshape(*lead, -1)]
    return np.concatenate(parts, -1)


def film_affine(adaptation: dict[str, Any], summary: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The conditioner (weights from the model's metadata) on a summary -> (gain, offset) per cell."""
    s = (summary - np.asarray(adaptation["summary_mean"])) / np.asarray(adaptation["summary_std"])
    hidden = np.maximum(s @ np.asarray(adaptation["w1"]).T + np.asarray(adaptation["b1"]), 0.0)
    out = hidden @ np.asarray(adaptation["w2"]).T + np.asarray(adaptation["b2"])
    cells = out.shape[-1] // 2
    gain = np.exp(LOG_GAIN_BOUND * np.tanh(out[..., :cells]))
    return gain, OFFSET_BOUND * np.tanh(out[..., cells:])


class FilmAdapter(DonningAdapter):
    """DonningAdapter for a conditioned model: the cells are standardised in the model's normalised
    units; once the first minute is read, its summary sets each cell's gain and offset, then both stay
    fixed (the same guard against following the activity). During the minute the gain is 1, offset 0."""

    def __init__(self, runner: Runner, rate_hz: float, track_drift: bool = False) -> None:
        super().__init__(runner, rate_hz, track_drift)
        norm = self.meta["normalization"]
        self.x_mean = np.asarray(norm["x_mean"], np.float64).reshape(-1)
        self.x_std = np.asarray(norm["x_std"], np.float64).reshape(-1)
        self.rows, self.cols = int(self.meta["grid_rows"]), int(self.meta["grid_cols"])
        self._first = np.zeros((self.needed, self.rows * self.cols))
        self.gain = np.ones(self.rows * self.cols)
        self.offset = np.zeros(self.rows * self.cols)

    def reset(self) -> None:
        super().reset()
        self.gain[:] = 1.0
        self.offset[:] = 0.0

    def model_units(self, flat: np.ndarray) -> np.ndarray:
        return cast(np.ndarray, (flat - self.x_mean) / self.x_std)

    def model_input(self, z: np.ndarray) -> np.ndarray:
        if self.adapting_just_ended:
            summary = donning_summary(self._first, self.rows, self.cols)
            self.gain, self.offset = film_affine(self.meta["adaptation"], summary)
        return cast(np.ndarray, (z * self.gain + self.offset) * self.x_std + self.x_mean)

    def remember(self, u: np.ndarray) -> None:
        self._first[self.frames - 1] = u
