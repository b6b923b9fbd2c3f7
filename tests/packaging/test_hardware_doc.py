"""docs/HARDWARE.md's wiring table and docs/hardware.svg are what the firmware has: regenerated from
pins.hpp and the core's own sensor map (via the emulator's INFO), they equal the files; and the map
is one a maker can build: every analog input reads exactly one sensor of each strap."""

import sys
from collections import Counter
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
from tools.hardware_map import DOC, SVG, markdown, pin_table, svg, wiring, with_table  # noqa: E402


@pytest.fixture(scope="module")
def rows():
    return wiring()


def test_the_documents_are_the_firmwares_wiring(rows):
    doc = DOC.read_text()
    assert with_table(doc, markdown(rows)) == doc, "run: python tools/hardware_map.py --write"
    assert SVG.read_text() == svg(rows), "run: python tools/hardware_map.py --write"


def test_every_input_reads_one_sensor_of_each_strap_and_each_strap_has_its_own_gate(rows):
    assert len(rows) == 28
    per_input = Counter((r["analog"], r["strap"]) for r in rows)
    assert set(per_input.values()) == {1} and len({r["analog"] for r in rows}) == 14
    gates = {r["strap"]: r["gate_pin"] for r in rows}
    assert len(set(gates.values())) == 2
    assert {(r["row"], r["col"]) for r in rows} == {(i, j) for i in range(4) for j in range(7)}


def test_a_pin_table_missing_from_pins_hpp_is_named():
    with pytest.raises(SystemExit, match="no kBankGate"):
        pin_table("constexpr uint8_t kBandInputs[14] = {A0};", "kBankGate")
