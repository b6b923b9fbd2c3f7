"""`telefmg view` in a real headless browser against the emulator, checked from the page itself (the
DOM): the grid follows the virtual arm, the frame counter keeps the stream's rate, a baseline shows
its new id, a model calibrated long ago says to calibrate again, the calibration's rest prompt shows
with its countdown, a recording started from the page is a readable file, the model's angles move,
an unplug shows as a reconnect, and two tabs watch at once."""

import shutil
import subprocess
import time
from pathlib import Path

import pytest
from loopback import free_port
from view_process import CLI, serve_view, wait_for

pytestmark = [pytest.mark.emulator, pytest.mark.slow]
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
needs_browser = pytest.mark.skipif(
    not (CHROMIUM and DRIVER), reason="needs chromium and chromium-driver (tools/system-deps.sh test installs them)"
)
UNPLUG_AT_S = 34  # after the recording test, which must not straddle it (with room for a loaded machine)
RELAX_S = 8.0  # the gestures scenario rests this long first


def model_calibrated_long_ago(folder: Path, minutes_ago: float) -> Path:
    """The shipped model, stamped as calibrated `minutes_ago` (what `telefmg calibrate` writes)."""
    import json

    import onnx

    from telefmg.inference import default_model_path

    m = onnx.load(str(default_model_path()))
    prop = m.metadata_props.add()
    made = time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(time.time() - 60 * minutes_ago))
    prop.key, prop.value = "calibration", json.dumps({"date": made})
    path = folder / "old.step.onnx"
    onnx.save(m, str(path))
    return path


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    port = free_port()
    model = model_calibrated_long_ago(tmp_path_factory.mktemp("model"), 90)
    sim = f"sim://?seed=2&scenario=gestures&minutes=10&faults=disconnect={UNPLUG_AT_S}:0.6"
    data = tmp_path_factory.mktemp("view-data")
    opts = Options()
    for a in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--window-size=1300,1100",
    ):
        opts.add_argument(a)
    opts.binary_location = CHROMIUM
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)  # first: the page must see the start
    server, url = serve_view(["--port", sim, "--model", str(model), "--out", str(data)], port)
    t0 = time.monotonic()  # about when the scenario (and the view's start-up baseline) began
    driver.get(url)
    # these tests read the 2-D panels: the 3-D hand (software WebGL here, a core's worth) is not drawn
    wait_for(lambda: driver.execute_script("return document.getElementById('show-3d') !== null"))
    driver.execute_script("document.getElementById('show-3d').checked = false;")
    yield driver, url, t0, data
    driver.quit()
    server.terminate()
    server.wait(timeout=10)


def text(driver, element_id: str) -> str:
    return driver.find_element("id", element_id).text


def cells(driver) -> list[str]:
    # one look, in one call: reading 28 cells one by one takes a third of a second, longer than a redraw
    return driver.execute_script("return [...document.querySelectorAll('#heatmap .cell')].map((c) => c.dataset.v);")


@needs_browser
def test_a_model_calibrated_long_ago_shows_the_note_to_calibrate_again(page):
    driver, *_ = page
    note = wait_for(lambda: text(driver, "model-note"))
    assert "calibrated 90 min ago" in note and "telefmg calibrate" in note


@needs_browser
def test_the_page_asks_to_relax_captures_a_baseline_and_only_then_shows_the_angles(page):
    driver, *_ = page
    seen = []  # (rest phase, its text, seconds left, baseline id, angles greyed, hand drawn live)
    deadline = time.monotonic() + 15
    while time.monotonic() < deadline and not (seen and seen[-1][0] == "ready"):
        look = driver.execute_script(  # one look at the page as drawn (the DOM between two redraws)
            "const t = (id) => document.getElementById(id).textContent;"
            "return [document.getElementById('rest').className.split(' ').pop(), t('rest-text'), t('rest-left'),"
            "t('baseline-id'), document.getElementById('angles').classList.contains('stale'),"
            "document.getElementById('hand3d').dataset.live || '0'];"
        )
        seen.append(tuple(look))
        time.sleep(0.1)
    phases = [s[0] for s in seen]
    # the page opens within the 2 s lead, or (on a loaded machine) once the capture has begun
    assert phases[0] in ("relax", "capturing") and "capturing" in phases and phases[-1] == "ready", seen
    for before in (s for s in seen if s[0] == "relax"):  # before the capture: asked to relax, a countdown
        assert "relax your arm" in before[1] and before[2].endswith(" s")
    during = next(s for s in seen if s[0] == "capturing")
    assert "keep the arm still" in during[1] and during[2].endswith(" s")
    before_baseline = [s for s in seen if s[3].endswith("(none captured)")]
    assert before_baseline and before_baseline[0] == seen[0]  # the page opened before the baseline existed
    assert all(s[4] and s[5] == "0" for s in before_baseline)  # and until then the angles and hand are greyed
    assert "no baseline yet" in text(driver, "warming") or seen[-1][0] == "ready"
    after = seen[-1]
    assert after[1].startswith("baseline ") and after[3].isdigit() and int(after[3]) >= 1
    wait_for(lambda: "stale" not in driver.find_element("id", "angles").get_attribute("class"))
    assert "no baseline" not in text(driver, "warming")


@needs_browser
def test_the_grid_follows_the_arm_and_the_counter_keeps_the_rate(page):
    driver, _, t0, _ = page
    # frames after the baseline: a relaxed arm reads near 0 (before it, raw counts of ~1000-2000)
    wait_for(lambda: all(abs(float(v)) < 300 for v in cells(driver)), timeout=5)
    f0, tf0 = int(text(driver, "frames")), time.monotonic()
    rest = []
    for _ in range(3):  # three looks at the resting arm: how much noise alone moves a cell
        rest.append([float(v) for v in cells(driver)])
        time.sleep(0.3)
    wait_for(lambda: time.monotonic() - t0 > RELAX_S + 6, timeout=RELAX_S + 10)  # into the fist (close_hand)
    f1, tf1 = int(text(driver, "frames")), time.monotonic()
    moving = [float(v) for v in cells(driver)]
    noise = max(abs(a - b) for a, b in zip(rest[0], rest[-1]))
    change = max(abs(a - b) for a, b in zip(rest[-1], moving))
    assert change > 5 * max(noise, 10), (noise, change)  # the gesture, not sensor noise
    assert abs((f1 - f0) / (tf1 - tf0) - 40) <= 0.05 * 40  # the shipped model's 40 Hz
    assert text(driver, "dev-kind") == "band" and text(driver, "frames-lost") == "0"


@needs_browser
def test_a_baseline_refused_while_moving_says_which_channel_moved_and_the_angles_move(page):
    driver, *_ = page
    driver.find_element("id", "btn-baseline").click()
    message = wait_for(lambda: text(driver, "message") if "refused" in text(driver, "message") else "", timeout=5)
    assert "the arm moved during capture: channel" in message and "spread" in message
    values = set()
    for _ in range(10):
        values.add(tuple(e.text for e in driver.find_elements("css selector", "#angles .pred-v")))
        time.sleep(0.3)
    assert len(values) >= 3 and all(v != "-" for v in next(iter(values)))


@needs_browser
def test_a_recording_started_from_the_page_is_a_readable_file(page):
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    driver, _, _, data = page
    out = data / "from_page.h5"  # a plain name from the page lands in the view's data folder
    field = driver.find_element("id", "rec-path")
    field.clear()
    field.send_keys(out.name)
    driver.find_element("id", "btn-rec-start").click()
    wait_for(lambda: "recording" in text(driver, "rec-status") and "frames" in text(driver, "rec-status"))
    time.sleep(2.0)
    driver.find_element("id", "btn-rec-stop").click()
    status = wait_for(lambda: text(driver, "rec-status") if text(driver, "rec-status").startswith("recorded") else "")
    n = int(status.split()[1])
    f = open_recording(out)
    session = load_session(f, list_sessions(f)[0])
    f.close()
    assert len(session["raw"]) == n  # every frame the page counted is in the file
    seq = session["seq"].astype(int)
    span_s = (session["t_device_us"][-1] - session["t_device_us"][0]) / 1e6
    assert (seq[1:] - seq[:-1] == 1).all()  # no frame missing in between
    # about the 2 s the button was held, by the band's own clock (a loaded machine delays the clicks)
    assert 1.5 <= span_s <= 3.5 and abs(n - 1 - 40 * span_s) <= 1


@needs_browser
def test_an_unplug_shows_as_a_reconnect_and_two_tabs_watch(page):
    driver, url, t0, _ = page
    driver.switch_to.new_window("tab")
    driver.get(url)
    wait_for(lambda: text(driver, "connected") == "connected")
    second = int(text(driver, "frames"))
    time.sleep(1.0)
    assert int(text(driver, "frames")) > second
    driver.switch_to.window(driver.window_handles[0])
    wait_for(lambda: text(driver, "reconnects") == "1", timeout=UNPLUG_AT_S + 15 - (time.monotonic() - t0))
    after = int(text(driver, "frames"))
    wait_for(lambda: int(text(driver, "frames")) > after + 20, timeout=5)


@needs_browser
def test_calibrate_shows_the_rest_prompt_with_its_countdown(page):
    # the whole timeline and the fit are checked over the WebSocket (test_guided.py); here, the page
    driver, *_ = page
    field = driver.find_element("id", "calib-out")
    field.clear()
    field.send_keys("me")
    driver.find_element("id", "btn-calibrate").click()
    shown = wait_for(lambda: text(driver, "calib-text") if text(driver, "calib-text").startswith("REST") else "")
    assert "forearm still" in shown and text(driver, "calib-left").endswith(" s")
    assert driver.find_element("id", "calib").is_displayed()


def test_view_refuses_a_busy_http_port_a_busy_band_and_a_model_for_another_grid(tmp_path):
    sim = subprocess.Popen(CLI + ["sim", "--seed", "3", "--minutes", "3"], stdout=subprocess.PIPE, text=True)
    band_pty = sim.stdout.readline().split(": ")[1].strip()
    glove_pty = sim.stdout.readline().split(": ")[1].strip()
    port = free_port()
    first, _ = serve_view(["--port", band_pty, "--no-model", "--out", str(tmp_path)], port)
    try:
        for args, words in (
            (["--port", "sim://?minutes=1", "--http-port", str(port)], "http port"),
            (["--port", band_pty, "--no-model", "--http-port", str(free_port())], "busy"),
            (["--port", glove_pty, "--http-port", str(free_port())], "grid 4x7 vs device 2x5"),
        ):
            r = subprocess.run(
                CLI + ["view", "--out", str(tmp_path), *args], capture_output=True, text=True, timeout=20
            )
            assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1 and words in r.stderr, r.stderr
    finally:
        first.terminate()
        first.wait(timeout=10)
        sim.terminate()
        sim.wait(timeout=10)
