"""What the error of a label set is measured in: joint angles in degrees (the glove's, and imported
ones in rad turned to deg), positions in cm (imported m turned to cm at load), any other physical unit
as itself; labels without one unit (z-scores, counts, mixed units) are scored by R^2 first."""

from __future__ import annotations

import math
import re

import numpy as np

__all__ = ["CONVERTED", "MEASURED", "converted", "error_unit", "r2_first", "r2_score", "key"]

# a label unit -> (the unit its errors are read in, the factor): applied to the labels when loaded
CONVERTED = {"rad": ("deg", 180.0 / math.pi), "m": ("cm", 100.0)}
MEASURED = ("deg", "cm", "mm", "N", "g", "kg")  # units whose absolute error a person reads as such


def converted(values: np.ndarray, units: tuple[str, ...]) -> tuple[np.ndarray, tuple[str, ...]]:
    """Labels in the units their errors are read in (rad -> deg, m -> cm), column by column."""
    out, names = values.astype(np.float32, copy=True), []
    for k, u in enumerate(units):
        to, factor = CONVERTED.get(u, (u, 1.0))
        out[:, k] *= np.float32(factor)
        names.append(to)
    return out, tuple(names)


def error_unit(sessions) -> str:
    """The one unit every label of these sessions shares ("deg" for joint angles), "" when they differ."""
    units = {u for s in sessions for u in (s.label_units or ("deg",))}
    return units.pop() if len(units) == 1 else ""


def r2_first(unit: str) -> bool:
    """Whether R^2 is the headline: no physical unit an error could be read in."""
    return unit not in MEASURED


def r2_score(y: np.ndarray, p: np.ndarray) -> float:
    """R^2 averaged over the label columns."""
    ss = ((y - y.mean(0)) ** 2).sum(0)
    return float(np.mean(1 - ((y - p) ** 2).sum(0) / np.maximum(ss, 1e-9)))


def key(unit: str) -> str:
    """A result key's suffix for the unit: mean_deg, mean_cm, mean_z (no one unit: mean_label_units)."""
    return re.sub(r"\W+", "_", unit).strip("_") or "label_units"
