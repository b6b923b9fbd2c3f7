"""Where a person puts a probe for each sensor: the Teensy 4.1 pins of firmware/ports/teensy41/pins.hpp
(a test holds the two equal) and the grid cell of the protocol's sensor map."""

from __future__ import annotations

from dataclasses import dataclass

from telefmg.protocol import BAND_GRID_COLS

__all__ = ["Place", "place", "BAND_ANALOG_PINS", "BANK_GATE_PINS", "STRAPS", "HARDWARE_DOC"]

BAND_ANALOG_PINS = tuple(f"A{k}" for k in range(14))  # kBandInputs
BANK_GATE_PINS = (2, 3)  # kBankGate: bank 0 powers the upper strap, bank 1 the lower
STRAPS = ("upper", "lower")
TEENSY41_PIN_OF_ANALOG = {f"A{k}": 14 + k for k in range(14)}
HARDWARE_DOC = "docs/HARDWARE.md"


@dataclass(frozen=True)
class Place:
    channel: int
    strap: str
    row: int
    col: int
    analog: str
    pin: int
    bank: int
    gate_pin: int

    def where(self) -> str:
        return (
            f"{self.strap} strap row {self.row} column {self.col}: input {self.analog} (pin {self.pin}), "
            f"bank {self.bank} gate pin {self.gate_pin}"
        )


def place(channel: int, bank: int, analog_input: int) -> Place:
    row, col = divmod(channel, BAND_GRID_COLS)
    analog = BAND_ANALOG_PINS[analog_input]
    return Place(channel, STRAPS[bank], row, col, analog, TEENSY41_PIN_OF_ANALOG[analog], bank, BANK_GATE_PINS[bank])
