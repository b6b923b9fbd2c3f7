"""One release number: VERSION, copied into every pyproject by `make version`, reported by the driver."""

import re
import subprocess
import sys
from pathlib import Path

import telefmg

REPO = Path(__file__).resolve().parents[2]
VERSION = (REPO / "VERSION").read_text().strip()


def test_every_package_and_the_driver_carry_the_one_version():
    found = {
        p: re.search(r'^version = "([^"]*)"$', (REPO / p / "pyproject.toml").read_text(), re.M).group(1)
        for p in ("host", "hil_sim", "model_export", "teleop", "view")
    }
    assert found == dict.fromkeys(found, VERSION)
    assert telefmg.__version__ == VERSION


def test_a_bad_version_is_refused_and_nothing_written():
    before = (REPO / "VERSION").read_text()
    r = subprocess.run([sys.executable, str(REPO / "tools" / "set_version.py"), "1.0"], capture_output=True, text=True)
    assert r.returncode == 2 and "is not X.Y.Z" in r.stderr
    assert (REPO / "VERSION").read_text() == before
