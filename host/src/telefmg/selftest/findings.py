"""What a self-test says: the DIAG reply and the guided stream as arrays, the findings and the report,
and the rules' numbers with the fix each verdict points to (verdicts.py says why each number holds)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from .timeline import Step
from .wiring import HARDWARE_DOC

__all__ = ["Passive", "Guided", "Finding", "Report", "FIX", "SENSOR_FAULTS"]

SHORT_COUNTS = 4070
OFF_LEAK_COUNTS = 40
STUCK_MIN_INPUTS = 3
NOISY_P2P_COUNTS = 24
NOISY_STEP_COUNTS = 10.0
DROP_FLOOR, DROP_SHARE, DROP_CONTEXT, DROP_MAX_FRAMES, DROP_MIN_EVENTS = 12, 0.4, 80, 20, 2
RESPONSE_COUNTS = 40
QUIET_COUNTS = 20
SWAP_RATIO = 2.0
RAIL_MIN = 4000
SENSOR_FAULTS = ("open", "short", "swap", "noisy", "intermittent", "stuck_pair")

FIX = {
    "open": f"a broken FSR tail or crimp: check {HARDWARE_DOC} 'Checks before power' 4 at this input",
    "short": f"the FSR's leads touch: look for a solder bridge or a crushed tail; {HARDWARE_DOC} check 3",
    "swap": f"two sensors sit in each other's places: swap their leads at the connector ({HARDWARE_DOC} wiring table)",
    "noisy": "a loose crimp or a broken shield: re-crimp, keep the lead away from the USB and Bluetooth wires",
    "intermittent": "a crimp that works only when pressed: wiggle the lead while watching `telefmg view`, re-crimp",
    "stuck_pair": "reads its pair too: the other bank's MOSFET stays on (see the bank finding)",
    "stuck_bank": "the MOSFET conducts with its gate off: check its gate resistor and pull-down "
    f"({HARDWARE_DOC} check 6), then the MOSFET",
    "leak": "the input floats or leaks to the supply: the 4.7 kOhm pull-down is missing or cold "
    f"({HARDWARE_DOC} check 2)",
    "rail": "the ADC reads its own reference low: the Teensy's 3.3 V is loaded down (check 1) or the board is damaged",
    "adc_bit": "an ADC bit never changes: a damaged Teensy, or an input pin shorted to a neighbour",
    "untested": "nothing about this sensor can be read while its pair is shorted and its bank stuck on: "
    "fix those two and run the self-test again",
    "quiet": "no reading relaxed, closed or open: press it (telefmg selftest --press) to tell a dead sensor "
    "from one that does not touch the skin",
}


@dataclass(frozen=True)
class Passive:
    """The DIAG reply (PROTOCOL.md), as arrays."""

    off: np.ndarray
    level: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    settle_us: np.ndarray
    rail: int
    bits_and: int
    bits_or: int
    elapsed_us: int
    reads: int

    @classmethod
    def of(cls, fields: dict[str, Any]) -> Passive:
        def arr(k: str) -> np.ndarray:
            return np.asarray(fields[k], np.int64)

        return cls(
            off=arr("off"),
            level=arr("level"),
            lo=arr("lo"),
            hi=arr("hi"),
            settle_us=arr("settle_us"),
            rail=int(fields["rail"]),
            bits_and=int(fields["bits_and"]),
            bits_or=int(fields["bits_or"]),
            elapsed_us=int(fields["elapsed_us"]),
            reads=int(fields["reads"]),
        )


@dataclass(frozen=True)
class Guided:
    """The streamed frames of the guided part: t (s from the first frame) and raw counts (T, 28)."""

    t: np.ndarray
    raw: np.ndarray
    steps: list[Step]

    def window(self, step: Step) -> np.ndarray:
        m = (self.t >= step.window[0]) & (self.t < step.window[1])
        return self.raw[m]


@dataclass
class Finding:
    # open, short, swap, noisy, intermittent, stuck_pair, stuck_bank, leak, rail, adc_bit; notes: quiet, untested
    kind: str
    channels: list[int]
    where: str
    evidence: str
    fix: str
    bank: int | None = None
    fails: bool = True  # False: a warning that does not fail the band

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


@dataclass
class Report:
    findings: list[Finding] = field(default_factory=list)
    sensors: list[dict[str, Any]] = field(default_factory=list)
    passive_s: float = 0.0
    guided_s: float = 0.0
    pressed: bool = False

    @property
    def passed(self) -> bool:
        return not any(f.fails for f in self.findings)

    def distrusted(self) -> list[int]:
        """Cells the models should treat as dead."""
        return sorted({c for f in self.findings if f.fails for c in f.channels})

    def as_dict(self) -> dict[str, Any]:
        return {
            "passed": self.passed,
            "pressed": self.pressed,
            "passive_s": round(self.passive_s, 3),
            "guided_s": round(self.guided_s, 3),
            "distrusted_cells": self.distrusted(),
            "findings": [f.as_dict() for f in self.findings],
            "sensors": self.sensors,
        }
