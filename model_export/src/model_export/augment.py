"""Augmentation from the band's physics, applied to each training chunk or window as one donning:
- rotation: the band sits a little round the forearm from where it sat (re-donning 3..10 deg,
  hil_sim's table); each band's columns shift by a fraction of a sensor, interpolated between
  neighbours, circularly on a band (its 7 sensors go round the arm), clamped at the edges of a flat grid;
- tension: the strap is a little tighter or looser (8..20 %): one gain per band;
- contact: each sensor sits on the curved skin a little differently (5..25 %): one gain per sensor;
- dropout: a sensor reads nothing (a broken lead, a cell off the skin): zero after the baseline;
- baseline error: the relaxed baseline was taken with a little tone left: a constant offset per
  sensor, in units of that sensor's spread;
- noise: Gaussian, in normalised units (TrainConfig.noise_std, as before).
The gains act on the calibrated (baseline-subtracted) reading, a first-order stand-in for their
effect on force; the amounts are the emulator's sourced ranges, never tuned on test sessions."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import torch

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["Augment", "augment_batch", "parse_augment", "PHYSICS"]


@dataclass(frozen=True)
class Augment:
    rotation_deg: float = 0.0  # s.d. of each band's rotation round the forearm
    tension_sd: float = 0.0  # log s.d. of one gain per band
    contact_sd: float = 0.0  # log s.d. of one gain per sensor
    dropout: float = 0.0  # probability that a sensor reads nothing
    baseline_sd: float = 0.0  # s.d. of a constant offset per sensor, in that sensor's spreads
    circular: bool = True  # columns go round the forearm (a band); False: a flat grid
    bands: int = 2  # row groups that move independently (the upper and the lower band)

    @property
    def active(self) -> bool:
        return any((self.rotation_deg, self.tension_sd, self.contact_sd, self.dropout, self.baseline_sd))

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict | None) -> Augment:
        return cls(**(d or {}))


# The middle of the emulator's sourced ranges (hil_sim/README.md, "Non-idealities")
PHYSICS = Augment(rotation_deg=6.5, tension_sd=0.14, contact_sd=0.15, dropout=0.02, baseline_sd=0.1)

_KEYS = {"rotation": "rotation_deg", "tension": "tension_sd", "contact": "contact_sd", "dropout": "dropout"}
_KEYS["baseline"] = "baseline_sd"


def parse_augment(text: str, circular: bool = True, bands: int = 2) -> Augment:
    """'physics', 'none' or 'rotation=6,tension=0.14,...' (keys: rotation, tension, contact, dropout,
    baseline)."""
    text = text.strip()
    if text in ("", "none"):
        return Augment(circular=circular, bands=bands)
    if text == "physics":
        return Augment(**{**PHYSICS.as_dict(), "circular": circular, "bands": bands})
    values: dict = {"circular": circular, "bands": bands}
    for part in text.split(","):
        key, _, value = part.partition("=")
        if key.strip() not in _KEYS:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"unknown augmentation {key.strip()!r}; use 'physics', 'none' or keys {', '.join(_KEYS)}",
            )
        try:
            number = float(value)
        except ValueError:
            number = -1.0
        if not math.isfinite(number) or number < 0 or (key.strip() == "dropout" and number >= 1):
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"augmentation {part!r} needs a number >= 0 (dropout < 1)")
        values[_KEYS[key.strip()]] = number
    return Augment(**values)


def _shift_columns(x: torch.Tensor, shift: torch.Tensor, circular: bool) -> torch.Tensor:
    """x (B, ..., C); shift (B,) in sensors: out[..., j] = x[..., j - shift], linear between sensors."""
    cols = x.shape[-1]
    k = torch.floor(shift)
    frac = (shift - k).view(-1, *([1] * (x.dim() - 1)))
    j = torch.arange(cols, device=x.device)
    lo = j[None] - k.long()[:, None]
    hi = lo - 1
    if circular:
        lo, hi = lo % cols, hi % cols
    else:
        lo, hi = lo.clamp(0, cols - 1), hi.clamp(0, cols - 1)
    shape = (x.shape[0], *([1] * (x.dim() - 2)), cols)
    take = lambda idx: torch.gather(x, -1, idx.view(shape).expand_as(x))  # noqa: E731
    return (1 - frac) * take(lo) + frac * take(hi)


def augment_batch(x: torch.Tensor, aug: Augment, spread: torch.Tensor, gen: torch.Generator) -> torch.Tensor:
    """x (B, T, rows, cols) calibrated readings, one donning per sample; spread (rows * cols,) each
    sensor's training spread (for the baseline error)."""
    if not aug.active:
        return x
    b, _, rows, cols = x.shape
    asked = max(aug.bands, 1)  # a count below one is one band
    bands = asked if rows % asked == 0 else 1
    per_band = rows // bands

    def normal(*shape):
        return torch.randn(*shape, generator=gen, device="cpu").to(x.device, x.dtype)

    out = x
    if aug.rotation_deg:
        parts = []
        for band in range(bands):
            shift = normal(b) * aug.rotation_deg / (360.0 / cols)
            parts.append(_shift_columns(out[:, :, band * per_band : (band + 1) * per_band], shift, aug.circular))
        out = torch.cat(parts, dim=2)
    gain = torch.ones(b, 1, rows, cols, device=x.device, dtype=x.dtype)
    if aug.tension_sd:
        gain = gain * torch.exp(aug.tension_sd * normal(b, 1, bands, 1)).repeat_interleave(per_band, dim=2)
    if aug.contact_sd:
        gain = gain * torch.exp(aug.contact_sd * normal(b, 1, rows, cols))
    out = out * gain
    if aug.baseline_sd:
        out = out + aug.baseline_sd * spread.view(1, 1, rows, cols).to(x.dtype) * normal(b, 1, rows, cols)
    if aug.dropout:  # a dead sensor reads nothing, offset or not
        alive = torch.rand(b, 1, rows, cols, generator=gen, device="cpu").to(x.device) >= aug.dropout
        out = out * alive.to(x.dtype)
    return out
