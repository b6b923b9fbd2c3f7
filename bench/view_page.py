"""`view_page_fps` and `view_page_max_fps`: `telefmg view` with every panel on (the shipped model at
40 Hz, the emulator's glove, --sim-hand) opened in Debian's headless Chromium (software WebGL,
SwiftShader). The page draws the 3-D hand on demand, each time a state arrives (30 a second) or the
camera moves: `view_page_fps` is the frames it drew a second over 8 s; `view_page_max_fps` the frames
a second when it draws on every animation frame for 5 s (what it could draw)."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def page_fps() -> tuple[float, float]:
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        http = s.getsockname()[1]
    sim = "sim://?seed=2&scenario=gestures&user=pop42&minutes=10"
    view = subprocess.Popen(
        [str(Path(sys.executable).with_name("telefmg")), "view", "--port", sim, "--glove", sim + "&device=glove"]
        + ["--sim-hand", "--http-port", str(http), "--out", tempfile.mkdtemp(prefix="telefmg-bench-page-")],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    url = view.stdout.readline().split()[2]
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking"):
        opts.add_argument(a)
    opts.add_argument("--window-size=1300,1400")
    opts.binary_location = shutil.which("chromium") or "chromium"
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver") or "chromedriver"), options=opts)
    try:
        driver.get(url)
        time.sleep(12)  # the start-up baseline, the model warmed up
        drawn = []
        for _ in range(8):  # the page's own count of the last second's frames
            time.sleep(1.0)
            drawn.append(driver.execute_script("return window.telefmgView.fps || 0"))
        flat_out = driver.execute_async_script(
            "const done = arguments[arguments.length - 1]; window.telefmgHand3d.measureMaxFps(5).then(done);"
        )
    finally:
        driver.quit()
        view.terminate()
        view.wait()
    return sum(drawn) / len(drawn), float(flat_out)
