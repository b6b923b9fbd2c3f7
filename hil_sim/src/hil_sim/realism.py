"""The strengths of the emulator's non-idealities: each a sourced range, one severity in [0, 1] for all.

A strength is `low + severity * (high - low)`; the severity is the one free number, fitted by
`python -m research.sim_calibration` to the paper's FC-NN error and stored in calibration.json beside this file.
Sources are listed in hil_sim/README.md ("Non-idealities").
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from importlib import resources
from typing import Any

__all__ = ["Effect", "EFFECTS", "Realism", "calibrated_severity", "CALIBRATION_FILE"]

CALIBRATION_FILE = "calibration.json"


@dataclass(frozen=True)
class Effect:
    name: str
    low: float
    high: float
    unit: str
    source: str


EFFECTS = {
    e.name: e
    for e in (
        # FSR-400 (Interlink FSR 400 Series Data Sheet, "Device Characteristics")
        Effect("fsr_hysteresis", 0.05, 0.15, "(R+ - R-)/R+", "datasheet: +10 % average"),
        Effect("fsr_creep_per_decade", 0.02, 0.05, "R change / log10(t)", "datasheet: < 5 % per log10(time)"),
        Effect("fsr_part_spread", 0.06, 0.06, "sd of gain", "datasheet: +-6 % part to part"),
        Effect("fsr_repeatability", 0.02, 0.02, "sd per donning", "datasheet: +-2 % single part"),
        Effect("fsr_turn_on_n", 0.1, 0.2, "N", "datasheet: actuation ~0.2 N min, as low as 0.1 N"),
        Effect("fsr_temp_per_k", 0.0025, 0.0025, "R change / K", "datasheet: -15 % from 25 to 85 C"),
        # skin, fat and the band on them
        Effect("skin_warming_k", 2.0, 6.0, "K over ~10 min", "estimate: skin under a band, 30 -> 33-36 C"),
        Effect("sweat_drift_sd", 0.02, 0.10, "sd of gain, tau 10 min", "estimate: datasheet humidity +10 %"),
        Effect("contact_spread", 0.05, 0.25, "sd of gain per donning", "estimate: curved skin under a strap"),
        Effect("don_rotation_deg", 3.0, 10.0, "uniform +-", "estimate: re-donning by eye"),
        Effect("don_shift_cm", 0.3, 1.0, "uniform +-", "estimate: re-donning by eye"),
        Effect("don_tension_sd", 0.08, 0.20, "sd of strap tension", "estimate"),
        Effect("skin_slip_per_rotation", 0.1, 0.3, "band turn / forearm turn", "estimate: soft-tissue artifact"),
        Effect("belly_shift_cm", 0.3, 1.0, "cm at full activation", "estimate: muscle shortening"),
        Effect("wrist_shift_cm_per_60deg", 0.3, 1.0, "cm", "estimate: tendon excursion at the wrist"),
        Effect("migration_cm_per_hour", 0.3, 2.0, "random walk sd", "estimate: band sliding in use"),
        Effect("band_load_share", 0.3, 1.0, "share of the 550 g band's inertia on the sensors", "estimate"),
        # the muscles behind the pressure
        Effect("effort_sd", 0.1, 0.4, "sd of drive gain, tau 3 s", "estimate: co-contraction varies"),
        # the glove as labeller
        Effect("glove_transmission_sd", 0.03, 0.10, "sd of sensor/joint angle ratio", "estimate: glove slip"),
        Effect("glove_play_deg", 1.0, 4.0, "deg backlash", "estimate: pot coupling play"),
        Effect("flex_hysteresis_deg", 1.0, 5.0, "deg", "flex-sensor surveys report several % of range"),
        Effect("flex_curve_sd", 0.05, 0.15, "sd of the curve exponent", "part spread of flex sensors"),
    )
}


def calibrated_severity() -> float:
    """The fitted severity (calibration.json); 0.5 when the file is missing."""
    try:
        text = resources.files("hil_sim").joinpath(CALIBRATION_FILE).read_text()
    except FileNotFoundError:
        return 0.5
    return float(json.loads(text)["severity"])


@dataclass(frozen=True)
class Realism:
    """Effect strengths at one severity; `Realism.at()` is the calibrated emulator."""

    severity: float
    fsr_hysteresis: float
    fsr_creep_per_decade: float
    fsr_part_spread: float
    fsr_repeatability: float
    fsr_turn_on_n: float
    fsr_temp_per_k: float
    skin_warming_k: float
    sweat_drift_sd: float
    contact_spread: float
    don_rotation_deg: float
    don_shift_cm: float
    don_tension_sd: float
    skin_slip_per_rotation: float
    belly_shift_cm: float
    wrist_shift_cm_per_60deg: float
    migration_cm_per_hour: float
    band_load_share: float
    effort_sd: float
    glove_transmission_sd: float
    glove_play_deg: float
    flex_hysteresis_deg: float
    flex_curve_sd: float

    @classmethod
    def at(cls, severity: float | None = None, **overrides: float) -> Realism:
        """Every effect at `severity` (default: the calibrated one), some overridden by name."""
        s = calibrated_severity() if severity is None else float(severity)
        if not 0.0 <= s <= 1.0:
            raise ValueError(f"severity {s} is outside 0..1")
        unknown = set(overrides) - set(EFFECTS)
        if unknown:
            raise ValueError(f"unknown effect(s) {', '.join(sorted(unknown))}; the effects: {', '.join(EFFECTS)}")
        values = {n: e.low + s * (e.high - e.low) for n, e in EFFECTS.items()}
        values.update(overrides)
        return cls(severity=s, **values)

    @classmethod
    def ideal(cls) -> Realism:
        """Every effect off: for tests that need the bare equations."""
        return cls.at(0.0, **{n: 0.0 for n in EFFECTS})

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)
