"""`telefmg infer` and `telefmg teleop` end to end on the emulator."""

import json
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from telefmg.hand.joints import JOINT_NAMES

pytestmark = pytest.mark.emulator  # drives the emulator itself (its ports, faults or truth)

CLI = [str(Path(sys.executable).with_name("telefmg"))]  # the console script: no source tree on sys.path


def test_infer_prints_json_lines_of_joint_angles_and_latency():
    r = subprocess.run(
        CLI + ["infer", "--port", "sim://?seed=2", "--count", "30", "--format", "jsonl"],
        capture_output=True,
        text=True,
        timeout=90,
    )
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in r.stdout.strip().splitlines()]
    assert len(rows) >= 30
    assert set(JOINT_NAMES) <= set(rows[0])
    assert all(-20 < rows[-1][j] < 130 for j in JOINT_NAMES)
    stats = json.loads(r.stderr.strip().splitlines()[-1])["latency"]
    assert stats["n"] >= 30 and stats["p50_ms"] > 0


def test_infer_refuses_a_rate_the_model_was_not_trained_at():
    r = subprocess.run(
        CLI + ["infer", "--port", "sim://", "--rate", "100", "--count", "5"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2 and "trained at 40 Hz" in r.stderr


def test_teleop_sends_documented_udp_commands():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(10)
    port = rx.getsockname()[1]
    p = subprocess.Popen(
        CLI
        + [
            "teleop",
            "--port",
            "sim://?seed=3",
            "--hand",
            "allegro",
            "--sink",
            f"udp://127.0.0.1:{port}",
            "--duration",
            "3",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    msgs = []
    rx.settimeout(1.0)
    while p.poll() is None or len(msgs) < 20:
        try:
            msgs.append(json.loads(rx.recv(65536)))
        except TimeoutError:
            if p.poll() is not None:
                break
    p.wait(timeout=60)
    rx.close()
    assert p.returncode == 0
    # while the model warms up (its first 63 frames) the hand gets no pose from it: no human_deg
    assert "human_deg" not in msgs[0] and msgs[0]["state"] in ("init", "hold", "easing", "open")
    m = [x for x in msgs if x["seq"] >= 0][-1]  # the last frame's command (seq -1: sent while frames were overdue)
    assert m["type"] == "telefmg.hand_command" and m["hand"] == "allegro" and len(m["joints"]) == 16
    assert m["state"] in ("live", "hold") and len(m["human_deg"]) == 10
    assert m["joints"]["ffj3"] <= 1.618 + 1e-6
