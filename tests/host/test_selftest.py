"""`telefmg selftest`: every fault of a hand-built band named at its sensor and pin, healthy bands pass,
and what the last self-test said reaches record, info, the view and the models."""

import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import telefmg
from telefmg.cli.infer import parse_dead_cells
from telefmg.errors import TeleFMGError
from telefmg.inference.dead_cells import DeadCells
from telefmg.selftest import guided_seconds, run_selftest
from telefmg.selftest.wiring import BAND_ANALOG_PINS, BANK_GATE_PINS

pytestmark = pytest.mark.emulator
REPO = Path(__file__).resolve().parents[2]
GUIDED = "sim://?scenario=selftest&realtime=0&minutes=2"


def selftest(hw: str = "", press: bool = True, extra: str = ""):
    with telefmg.open(f"{GUIDED}&hw={hw}{extra}") as band:
        return run_selftest(band, press=press, show=lambda s: None)


def test_every_kind_of_fault_is_named_at_its_sensor_and_pin():
    r = selftest("open:5,short:12,swap:3-17,stuck_bank:1,noisy:20,intermittent:22")
    got = {(f.kind, tuple(f.channels), f.bank) for f in r.findings if f.fails}
    assert got == {
        ("open", (5,), None),
        ("short", (12,), None),
        ("swap", (3, 17), None),
        ("stuck_bank", (), 1),
        ("noisy", (20,), None),
        ("intermittent", (22,), None),
    }
    assert not r.passed and r.distrusted() == [3, 5, 12, 17, 20, 22]
    opened = next(f for f in r.findings if f.kind == "open")
    # channel 5: upper strap, row 0, column 5, analog input A5 = Teensy pin 19, bank 0 gate on pin 2
    assert opened.where == "upper strap row 0 column 5: input A5 (pin 19), bank 0 gate pin 2"
    assert "HARDWARE.md" in opened.fix
    stuck = next(f for f in r.findings if f.kind == "stuck_bank")
    assert "gate pin 3" in stuck.where
    verdicts = {s["channel"]: s["verdict"] for s in r.sensors}
    assert verdicts[20] == "noisy" and verdicts[12] == "stuck_pair, short"  # bank 0 reads its pair too
    assert verdicts[0] == "stuck_pair" and verdicts[14] == "ok"


@pytest.mark.parametrize("user, severity", [("train", 0.0), ("user2", 1.0), ("pop77", 0.5)])
def test_healthy_bands_pass(user, severity):
    r = selftest(extra=f"&user={user}&severity={severity}&seed=5")
    assert r.passed, [(f.kind, f.channels, f.evidence) for f in r.findings]
    assert all(s["verdict"] == "ok" for s in r.sensors)


def test_without_presses_a_dead_cell_is_only_quiet_and_the_guided_part_is_short():
    r = selftest("open:5", press=False)
    assert r.passed and [(f.kind, f.channels, f.fails) for f in r.findings] == [("quiet", [5], False)]
    assert r.guided_s == guided_seconds(False) < 7
    assert guided_seconds(True) <= 20  # the person's time with every cell pressed


def test_the_cli_reports_json_exits_1_and_record_info_and_the_models_hear_of_it(tmp_path, telefmg_cmd, monkeypatch):
    env = {"XDG_STATE_HOME": str(tmp_path), "PATH": "/usr/bin:/bin", "MUJOCO_GL": "osmesa"}
    port = f"{GUIDED}&hw=short:12"
    r = subprocess.run([*telefmg_cmd, "selftest", "--port", port, "--json"], capture_output=True, text=True, env=env)
    assert r.returncode == 1, r.stderr
    report = json.loads(r.stdout)
    assert report["passed"] is False and report["distrusted_cells"] == [12] and len(report["sensors"]) == 28
    assert "RELAX" in r.stderr  # the prompts go to stderr, the report alone to stdout
    info = subprocess.run([*telefmg_cmd, "info", "--port", port, "--json"], capture_output=True, text=True, env=env)
    assert json.loads(info.stdout)["selftest"]["distrusted_cells"] == [12]
    rec = subprocess.run(
        [
            *telefmg_cmd,
            "record",
            "--port",
            port,
            "--duration",
            "0.5",
            "--out",
            str(tmp_path / "s.h5"),
            "--baseline-frames",
            "0",
        ],
        capture_output=True,
        text=True,
        env=env,
    )
    assert "failed its self-test" in rec.stderr and "cells [12]" in rec.stderr
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    assert parse_dead_cells("selftest", port) == [12]  # --dead-cells selftest: the models skip them
    ok = subprocess.run(
        [*telefmg_cmd, "selftest", "--port", GUIDED, "--passive"], capture_output=True, text=True, env=env
    )
    assert ok.returncode == 0 and "self-test passed" in ok.stdout


def test_dead_cells_read_as_their_baseline_for_the_model():
    class Echo:
        meta: dict = {}
        warming_up = False

        def reset(self):
            pass

        def step(self, frame):
            return np.asarray(frame).reshape(-1)

    out = DeadCells(Echo(), [3, 17]).step(np.arange(28, dtype=np.float32).reshape(4, 7) + 1)
    assert out[3] == 0 and out[17] == 0 and out[4] == 5
    with pytest.raises(TeleFMGError, match="channels 0..27"):
        parse_dead_cells("3,40", "sim://")


def test_an_old_band_is_told_to_update_its_firmware():
    import dataclasses

    with telefmg.open("sim://?scenario=relax&realtime=0") as band:
        band._reader.info = dataclasses.replace(band.info, protocol_version=2)
        with pytest.raises(TeleFMGError, match="needs v3: flash the current firmware"):
            band.diagnose()


def test_the_probe_places_are_the_firmware_pin_map():
    text = (REPO / "firmware" / "ports" / "teensy41" / "pins.hpp").read_text()
    inputs = re.search(r"kBandInputs\[\d+\]\s*=\s*\{([^}]*)\}", text).group(1)
    gates = re.search(r"kBankGate\[\d+\]\s*=\s*\{([^}]*)\}", text).group(1)
    assert tuple(v.strip() for v in inputs.split(",")) == BAND_ANALOG_PINS
    assert tuple(int(v) for v in gates.split(",")) == BANK_GATE_PINS


def test_the_view_shows_the_last_self_test_of_its_port(tmp_path, monkeypatch):
    from telefmg_view.snapshot import SelftestWatch

    from telefmg.selftest.store import remember

    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path))
    port = f"{GUIDED}&hw=open:5"
    watch = SelftestWatch(port)
    assert watch.get() is None  # never tested: nothing drawn
    remember(port, selftest("open:5"))
    watch.REREAD_S = 0.0
    shown = watch.get()
    assert shown["passed"] is False and shown["distrusted"] == [5] and "open" in shown["findings"][0]


def test_a_sensor_its_shorted_pair_holds_at_the_rail_is_said_to_be_untested():
    r = selftest("stuck_bank:0,short:2,noisy:16")
    notes = [(f.kind, f.channels, f.fails) for f in r.findings if f.kind == "untested"]
    assert notes == [("untested", [16], False)]


def test_a_stuck_adc_bit_is_found_from_diag_alone():
    from telefmg.selftest import Passive, judge

    levels = np.linspace(300, 3000, 28).astype(int) + np.arange(28) * 7 % 13  # as irregular as real counts

    def passive(stuck_high: int = 0, stuck_low: int = 0xFFFF) -> Passive:
        lv = (levels | stuck_high) & stuck_low
        bits_and, bits_or = 0xFFFF, 0
        for v in lv:
            bits_and &= int(v)
            bits_or |= int(v)
        return Passive.of(
            dict(
                off=[0] * 14,
                level=lv,
                lo=lv,
                hi=lv,
                settle_us=[20] * 14,
                rail=4095,
                bits_and=bits_and,
                bits_or=bits_or,
                elapsed_us=70000,
                reads=32,
            )
        )

    sensors = [(ch // 14, (ch // 7 % 2) * 7 + ch % 7) for ch in range(28)]
    assert judge(passive(), None, sensors).passed
    high = judge(passive(stuck_high=1 << 4), None, sensors)
    assert [(f.kind, f.evidence) for f in high.findings] == [("adc_bit", "bit 4 is set in every sample")]
    low = judge(passive(stuck_low=~(1 << 7) & 0xFFFF), None, sensors)
    assert [(f.kind, f.evidence) for f in low.findings] == [("adc_bit", "bit 7 is set in no sample")]
