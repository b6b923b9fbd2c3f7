"""Glove readings -> joint angles. A calibration maps each channel's counts to degrees through the
reference poses (piecewise linear, extrapolated at the ends); the nominal one follows the stock
sensors' curves (2.2" flex sensor over a 47 kOhm divider, linear 10 kOhm potentiometer)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import cast

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import ADC_MAX

from .joints import JOINT_NAMES
from .poses import REFERENCE_POSES

__all__ = ["GloveCalibration", "REFERENCE_POSES", "nominal_calibration", "flex_fraction", "pot_fraction"]


@dataclass
class GloveCalibration:
    counts: np.ndarray  # (P, 10) mean counts per reference pose
    angles: np.ndarray  # (P, 10) degrees of those poses
    source: str = "nominal"

    def apply(self, raw: np.ndarray) -> np.ndarray:
        raw = np.asarray(raw, dtype=np.float64)
        out = np.empty(raw.shape, dtype=np.float32)
        for j in range(10):
            c, a = self.counts[:, j], self.angles[:, j]
            order = np.argsort(c)
            c, a = c[order], a[order]
            x = raw[..., j]
            y = np.interp(x, c, a)
            lo = x < c[0]
            hi = x > c[-1]
            y = np.where(lo, a[0] + (x - c[0]) * (a[1] - a[0]) / max(c[1] - c[0], 1e-9), y)
            y = np.where(hi, a[-1] + (x - c[-1]) * (a[-1] - a[-2]) / max(c[-1] - c[-2], 1e-9), y)
            out[..., j] = y
        return out

    def to_json(self) -> str:
        return json.dumps(
            {
                "format": "telefmg-glove-calibration",
                "version": 1,
                "joints": list(JOINT_NAMES),
                "counts": self.counts.tolist(),
                "angles": self.angles.tolist(),
                "source": self.source,
            }
        )

    def save(self, path: str | Path) -> None:
        Path(path).write_text(self.to_json() + "\n")

    @classmethod
    def from_json(cls, text: str) -> GloveCalibration:
        try:
            d = json.loads(text)
            if d.get("format") != "telefmg-glove-calibration":
                raise ValueError("not a glove calibration")
            counts, angles = np.array(d["counts"], float), np.array(d["angles"], float)
            if counts.shape != angles.shape or counts.ndim != 2 or counts.shape[1] != 10 or counts.shape[0] < 2:
                raise ValueError("counts and angles must both be (poses >= 2, 10)")
        except (ValueError, KeyError, TypeError) as e:
            raise TeleFMGError(
                ErrorCode.BAD_FILE, f"bad glove calibration: {e}; make one with `telefmg glove-calibrate`"
            ) from None
        return cls(counts, angles, d.get("source", "file"))

    @classmethod
    def load(cls, path: str | Path) -> GloveCalibration:
        try:
            return cls.from_json(Path(path).read_text())
        except OSError as e:
            raise TeleFMGError(ErrorCode.BAD_FILE, f"cannot read glove calibration {path}: {e}") from None

    @classmethod
    def from_poses(cls, pose_counts: dict[str, np.ndarray]) -> GloveCalibration:
        names = [n for n in REFERENCE_POSES if n in pose_counts]
        if len(names) < 2:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "glove calibration needs at least the flat and fist poses")
        counts = np.stack([pose_counts[n] for n in names])
        spread = np.abs(counts[-1] - counts[0])
        if (spread < 20).any():
            bad = [JOINT_NAMES[j] for j in np.flatnonzero(spread < 20)]
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"sensors barely changed between poses: {', '.join(bad)}; "
                "check the glove's wiring and repeat the poses",
            )
        return cls(counts, np.stack([REFERENCE_POSES[n] for n in names]), "poses:" + ",".join(names))


def flex_fraction(theta: np.ndarray, exponent: float | np.ndarray = 1.4) -> np.ndarray:
    """Stock 2.2" flex sensor over a 47 kOhm divider: output as a fraction of the supply (falls as it
    bends); `exponent` is the curve's shape (1.4 nominal; parts differ)."""
    r = 25e3 * (1 + 1.6 * (np.clip(theta, 0, 120) / 90.0) ** exponent)
    return cast(np.ndarray, 47e3 / (r + 47e3))


def pot_fraction(theta: np.ndarray) -> np.ndarray:
    """Linear 10 kOhm potentiometer with its wiper's small nonlinearity, as a fraction of the supply."""
    th = np.clip(theta, -10, 120)
    return cast(np.ndarray, 0.1 + 0.8 * th / 110.0 + 0.03 * np.sin(np.pi * th / 110.0))


def nominal_calibration() -> GloveCalibration:
    """From the stock sensors' nominal curves, sampled every 10 degrees."""
    theta = np.arange(0, 101, 10.0)
    full = ADC_MAX
    counts = np.concatenate(
        [np.stack([full * flex_fraction(theta)] * 5, 1), np.stack([full * pot_fraction(theta)] * 5, 1)], 1
    )
    return GloveCalibration(counts, np.stack([theta] * 10, 1), "nominal")
