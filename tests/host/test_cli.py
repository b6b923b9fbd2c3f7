"""The CLI as a user runs it: output formats, and one-line errors with a non-zero exit."""

import json
import os
import subprocess
import sys
import threading
import tty
from pathlib import Path

import pytest

from telefmg.protocol import FrameSplitter, MsgType, decode, encode_frame

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)

CLI = [str(Path(sys.executable).with_name("telefmg"))]  # the console script: no source tree on sys.path


def run(*args, timeout=60):
    return subprocess.run(CLI + list(args), capture_output=True, text=True, timeout=timeout)


def test_stream_jsonl_prints_200_frames():
    r = run("stream", "--port", "sim://", "--count", "200", "--format", "jsonl")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 200
    rows = [json.loads(line) for line in lines]
    assert [x["seq"] for x in rows] == list(range(rows[0]["seq"], rows[0]["seq"] + 200))
    for x in rows:
        assert {"seq", "t_device_us", "t_host", "raw", "calibrated"} <= set(x)
        assert len(x["raw"]) == 28 and all(isinstance(v, int) for v in x["raw"])
        assert len(x["calibrated"]) == 28
    assert rows[-1]["t_device_us"] > rows[0]["t_device_us"]


def test_stream_csv_has_a_header_and_rows():
    r = run("stream", "--port", "sim://", "--count", "5", "--format", "csv", "--raw")
    lines = r.stdout.strip().splitlines()
    assert lines[0].startswith("seq,t_device_us,t_host,flags,raw0") and len(lines) == 6
    assert len(lines[1].split(",")) == 4 + 28


def test_info_json_describes_the_band():
    r = run("info", "--port", "sim://", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["device_kind"] == "band" and d["protocol_version"] == 3 and d["grid_shape"] == [4, 7]
    assert len(d["sensor_map"]) == 28
    assert d["sensor_map"][20] == {"channel": 20, "bank": 1, "input": 6, "row": 2, "col": 6}


def test_unknown_port_names_the_ports_that_exist():
    r = run("info", "--port", "/dev/ttyNOPE")
    assert r.returncode != 0
    assert r.stderr.count("\n") == 1 and "no such port" in r.stderr and "sim://" in r.stderr
    assert "Traceback" not in r.stderr


def test_bad_arguments_get_one_line_errors():
    for args in (
        ["stream", "--port", "sim://", "--count", "0"],
        ["stream", "--port", "sim://?colour=red"],
        ["sim-dataset", "--out", "/tmp/x", "--user", "nobody"],
    ):
        r = run(*args)
        assert r.returncode != 0 and "Traceback" not in r.stderr, args


def test_baseline_refused_when_the_arm_moves():
    r = run("baseline", "--port", "sim://?scenario=all&minutes=0.2&seed=2", "--frames", "200", "--max-spread", "20")
    assert r.returncode == 2
    assert "arm moved" in r.stderr and "channel" in r.stderr


def test_baseline_accepted_at_rest():
    r = run("baseline", "--port", "sim://?scenario=relax", "--frames", "40", "--max-spread", "60", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["id"] == 1 and len(d["mean"]) == 28 and max(d["spread"]) <= 60


@pytest.fixture
def future_device():
    """A device on a pty that speaks protocol v3."""
    master, slave = os.openpty()
    tty.setraw(slave)
    stop = threading.Event()

    def serve():
        sp = FrameSplitter()
        os.set_blocking(master, False)
        while not stop.is_set():
            try:
                data = os.read(master, 4096)
            except BlockingIOError:
                stop.wait(0.01)
                continue
            except OSError:
                return
            for _, payload in sp.feed(data):
                m = decode(payload)
                if m.type == MsgType.PING:
                    os.write(master, encode_frame(MsgType.ACK, {"cmd_type": 1, "value": m["token"]}))
                elif m.type == MsgType.GET_INFO:
                    os.write(
                        master,
                        encode_frame(
                            MsgType.INFO,
                            dict(
                                protocol_version=4,
                                fw_major=3,
                                fw_minor=0,
                                fw_patch=0,
                                device_kind=1,
                                link=1,
                                link_bytes_per_s=10**6,
                                rate_min=1,
                                rate_max=1000,
                                rate_default=40,
                                rate_link_max=1000,
                                rate_current=0,
                                settle_us=100,
                                oversampling=4,
                                grid_rows=4,
                                grid_cols=7,
                                n=0,
                                sensors=[],
                                model_id=0,
                                model_capacity=0,
                                output=1,
                            ),
                        ),
                    )

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    yield os.ttyname(slave)
    stop.set()
    os.close(master)
    os.close(slave)


def test_incompatible_protocol_version_is_refused_with_both_versions(future_device):
    r = run("info", "--port", future_device)
    assert r.returncode == 2
    assert "protocol v4" in r.stderr and "v3" in r.stderr and "update the driver" in r.stderr


def test_record_takes_port_like_every_command_and_the_old_band_spelling_with_a_note(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    cli = [str(Path(sys.executable).with_name("telefmg"))]
    out = tmp_path / "old.h5"
    r = subprocess.run(
        cli + ["record", "--band", "sim://?seed=2", "--out", str(out), "--duration", "1"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0 and out.exists(), r.stderr
    assert "--band is now --port" in r.stderr


def test_every_options_help_states_its_default_once():
    import argparse

    from telefmg.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    twice = {}
    for name, p in sub.choices.items():
        formatter = p._get_formatter()
        for action in p._actions:
            if not action.option_strings or action.help in (None, argparse.SUPPRESS):
                continue
            shown = formatter._expand_help(action)  # what --help prints for it
            if shown.lower().count("default") > 1 or "(default: None)" in shown:
                twice[f"{name} {action.option_strings[0]}"] = shown
    assert twice == {}
