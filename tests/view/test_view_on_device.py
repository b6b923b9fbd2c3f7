"""`telefmg view --on-device`: the page shows the band's own angles (the model in its flash) beside
its pressure frames, with no model on the host; read from the page's own state endpoint."""

import json
import subprocess
import time
import urllib.request
from importlib import resources

import pytest
from loopback import free_port
from view_process import CLI, serve_view

pytestmark = pytest.mark.emulator
BLOB = resources.files("telefmg") / "assets" / "tcn_demo.fmgm"


def test_the_view_shows_the_bands_own_angles_beside_its_frames(tmp_path):
    port = free_port()
    args = ["--on-device", "--out", str(tmp_path), "--port", f"sim://?model={BLOB}&scenario=gestures&seed=3"]
    p, url = serve_view(args, port)
    try:
        url = url.replace("/?token=", "/api/state?token=")
        seen, deadline = [], time.monotonic() + 20
        while time.monotonic() < deadline and len(seen) < 6:
            s = json.loads(urllib.request.urlopen(url, timeout=5).read())
            if s["angles"] is not None and not s["warming_up"] and s["frame"] is not None:
                seen.append(s)
            time.sleep(0.5)
    finally:
        p.terminate()
        p.wait(timeout=10)
    assert len(seen) == 6, "the band's angles never showed"
    assert all(s["on_device"] and s["model_note"] is None and len(s["angles"]) == 10 for s in seen)
    assert seen[-1]["link"]["frames"] > seen[0]["link"]["frames"]  # DATA keeps flowing for the grid
    assert len({tuple(s["angles"]) for s in seen}) > 1  # they are live, not one value held


def test_view_on_device_refuses_a_band_without_a_model_and_a_host_model_beside_it(tmp_path):
    for extra, words in (([], "no model of its own"), (["--model", "x.onnx"], "leave out --model")):
        r = subprocess.run(
            CLI + ["view", "--on-device", "--port", "sim://?minutes=1", "--http-port", str(free_port()), *extra],
            capture_output=True,
            text=True,
            timeout=30,
            cwd=tmp_path,
        )
        assert r.returncode != 0 and words in r.stderr and "Traceback" not in r.stderr, r.stderr
