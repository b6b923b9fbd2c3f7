"""What a new user sees: help for every command and option, headers that read, warnings when the
device drops frames, warming-up predictions marked, progress on long work."""

import argparse
import json
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

import telefmg
from telefmg.cli import build_parser

CLI = [str(Path(sys.executable).with_name("telefmg"))]  # the console script: no source tree on sys.path


def _commands():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_every_command_has_a_description_and_every_option_a_help_with_its_default():
    commands = _commands()
    for name in ("info", "stream", "inspect", "devices", "record", "infer", "teleop", "table3", "sim", "train"):
        assert name in commands
    for name, p in commands.items():
        assert p.description, name
        for action in p._actions:
            if isinstance(action, argparse._HelpAction):
                continue
            assert action.help, f"{name} {action.option_strings or action.dest}"
        text = p.format_help()
        for action in p._actions:
            if action.default not in (None, False, argparse.SUPPRESS) and action.option_strings:
                assert "(default:" in action.help or "%(default)" in action.help or "(default:" in text, name
    assert "takes minutes" in commands["table3"].description


@pytest.mark.emulator
def test_stream_prints_a_header_row_and_warns_once_per_drop_burst():
    r = subprocess.run(
        CLI + ["stream", "--port", "sim://?seed=2&minutes=1", "--count", "3"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert r.returncode == 0 and r.stdout.splitlines()[0].split()[:3] == ["seq", "t_dev_s", "cal0"]
    r = subprocess.run(
        CLI
        + [
            "stream",
            "--port",
            "sim://?seed=2&minutes=1&faults=stall=300@1,stall=200@1.3",
            "--count",
            "1400",
            "--rate",
            "400",
            "--stats",
        ],
        capture_output=True,
        text=True,
        timeout=30,
    )
    warnings = [line for line in r.stderr.splitlines() if "warning: the device dropped" in line]
    stats = json.loads(r.stderr.splitlines()[-1])
    assert r.returncode == 0 and stats["host"]["device_dropped"] > 0
    assert 2 <= len(warnings) <= stats["host"]["sequence_gaps"]  # one per burst, not one per frame


@pytest.mark.emulator
def test_infer_names_joints_in_full_and_marks_the_warm_up():
    r = subprocess.run(
        CLI + ["infer", "--port", "sim://?seed=2&minutes=1", "--count", "3"], capture_output=True, text=True, timeout=60
    )
    header = r.stdout.splitlines()[0].split()
    assert header[1:3] == ["thumb_mcp", "index_mcp"] and "thumb_pip" in header
    r = subprocess.run(
        CLI + ["infer", "--port", "sim://?seed=2&minutes=1", "--count", "100", "--format", "jsonl"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    rows = [json.loads(line) for line in r.stdout.splitlines()]
    warm = [row["warming_up"] for row in rows]
    assert warm[:60] == [True] * 60 and warm[-10:] == [False] * 10 and warm.count(True) == 63  # window - 1


@pytest.mark.emulator
def test_record_shows_progress_and_stores_the_acknowledged_rate(tmp_path):
    out = tmp_path / "p.h5"
    r = subprocess.run(
        CLI
        + [
            "record",
            "--port",
            "sim://?seed=2&minutes=1",
            "--out",
            str(out),
            "--duration",
            "5.5",
            "--rate",
            "100",
            "--baseline-frames",
            "0",
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    assert any(line.startswith(f"recording {out}: 5/6 s") or "/6 s" in line for line in r.stderr.splitlines())
    with h5py.File(out, "r") as f:
        assert f["session_000"].attrs["rate_hz"] == 100


@pytest.mark.emulator
def test_stop_capture_start_is_no_gap_in_the_sequence():
    with telefmg.open("sim://?seed=2&minutes=1&scenario=relax") as band:
        band.start(100)
        band.read(50, timeout=5)
        band.stop()
        band.capture_baseline(30, 400)  # scans while stopped
        band.start(100)
        band.read(50, timeout=5)
        assert band.stats.frames_lost == 0 and band.stats.sequence_gaps == 0
