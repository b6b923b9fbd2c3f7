import os
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def pytest_addoption(parser):
    parser.addoption(
        "--port",
        default=None,
        help="run the device suites (tests/device) on this band (a path or pyserial URL) instead of the "
        "emulator; suites that need the emulator's own handle are skipped",
    )


# Suites that measure rates, latencies or real-time timelines: under pytest-xdist (make test runs two
# workers) they all go to one worker, one after another, so no two of them share the machine.
REALTIME = {
    "view/test_view.py",
    "view/test_view_access.py",
    "view/test_guided.py",
    "device/test_band.py",
    "hil_sim/test_bluetooth_link.py",
    "hil_sim/test_e2e_stream.py",
    "hil_sim/test_faults.py",
    "hil_sim/test_noisy_line.py",
    "hil_sim/test_sim_url.py",
    "host/test_cli_polish.py",
    "host/test_device.py",
    "host/test_recording.py",
    "host/test_timesync.py",
    "host/test_wire_sync.py",
    "teleop/test_cli_teleop.py",
    "teleop/test_inference.py",
    "teleop/test_lsl.py",
}

ONE_WORKER = {
    "packaging/test_wheels.py",
    "models/test_training.py",
    "models/test_distributed.py",
    "view/test_view_panels.py",  # its tests follow one view's timeline (the loss, then the recording)
}


SLOW = {
    line.strip()
    for line in (REPO / "tests" / "slow.txt").read_text().splitlines()
    if line.strip() and not line.startswith("#")
}


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.nodeid in SLOW:  # measured over 8 s: make test-slow's tier (tests/slow.txt)
            item.add_marker(pytest.mark.slow)
        rel = Path(str(item.fspath)).relative_to(REPO / "tests").as_posix()
        if rel in REALTIME:
            item.add_marker(pytest.mark.xdist_group("realtime"))
        elif rel in ONE_WORKER:  # a module fixture too costly to build on two workers
            item.add_marker(pytest.mark.xdist_group(rel))
    if config.getoption("--port") is None:
        return
    skip = pytest.mark.skip(reason="needs the emulator's own handle; --port runs on a real band")
    for item in items:
        if "emulator" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def band_url(request):
    """The band the device suites run on: --port, else the emulator."""
    return request.config.getoption("--port") or "sim://?seed=1&scenario=relax"


@pytest.fixture
def telefmg_cmd():
    return [str(Path(sys.executable).with_name("telefmg"))]


@pytest.fixture
def repo():
    return REPO


os.environ.setdefault("MUJOCO_GL", "osmesa")
