"""docs/view.png: `telefmg view` on the emulator's gesture scenario with its glove and --sim-hand, in
headless Chromium: the start-up baseline at rest, a short recording made from the page (so the list
shows one), then the picture while the virtual user makes a gesture.

usage: .venv/bin/python tools/view_screenshot.py [OUT.png]"""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else "docs/view.png")
PORT = 8093
SIM = "sim://?seed=2&scenario=gestures&user=pop42&minutes=5"
cli = str(Path(sys.executable).with_name("telefmg"))
server = subprocess.Popen(
    [cli, "view", "--port", SIM, "--glove", SIM + "&device=glove", "--sim-hand", "--http-port", str(PORT)]
    + ["--out", tempfile.mkdtemp(prefix="telefmg-screenshot-")],
    stdout=subprocess.PIPE,
    text=True,
)
url = server.stdout.readline().split()[2]  # with the run's token
opts = Options()
for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking"):
    opts.add_argument(a)
opts.add_argument("--window-size=1300,1750")
opts.binary_location = "/usr/bin/chromium"
driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
try:
    driver.get(url)
    time.sleep(12)  # the rest and the start-up baseline
    driver.find_element("id", "btn-rec-start").click()
    time.sleep(3)
    driver.find_element("id", "btn-rec-stop").click()
    time.sleep(6)  # into a gesture, with 10 s of plots behind it
    driver.save_screenshot(str(OUT))
    print(OUT)
finally:
    driver.quit()
    server.terminate()
