"""The view's second-version panels in a real headless browser, each checked from the page's own state:
the 3-D hand's scene graph against MuJoCo's forward kinematics of the commanded (and, with --sim-hand,
the reached) joints; the angle plot's last 10 s of prediction and glove; a loss injected with faults=
marked in the link's sparkline at its time; a recording made from the page downloaded and opened."""

import shutil
import time
import urllib.error
import urllib.request

import numpy as np
import pytest
from loopback import free_port
from view_process import serve_view
from view_process import wait_for as wait_for_shown

pytestmark = [pytest.mark.emulator, pytest.mark.slow]
CHROMIUM, DRIVER = shutil.which("chromium"), shutil.which("chromedriver")
needs_browser = pytest.mark.skipif(
    not (CHROMIUM and DRIVER), reason="needs chromium and chromium-driver (tools/system-deps.sh test installs them)"
)
LOSS_AT_S, LOSS_FOR_S = 16.0, 1.5  # the host stops reading: the band drops frames, counted in its DATA


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    from selenium import webdriver
    from selenium.webdriver.chrome.options import Options
    from selenium.webdriver.chrome.service import Service

    port = free_port()
    sim = f"sim://?seed=4&scenario=gestures&user=pop42&minutes=10&faults=noread={LOSS_AT_S}:{LOSS_FOR_S}"
    data, downloads = tmp_path_factory.mktemp("view-data"), tmp_path_factory.mktemp("downloads")
    opts = Options()
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking"):
        opts.add_argument(a)
    opts.add_argument("--window-size=1300,1400")
    opts.add_experimental_option(
        "prefs", {"download.default_directory": str(downloads), "download.prompt_for_download": False}
    )
    opts.binary_location = CHROMIUM
    driver = webdriver.Chrome(service=Service(DRIVER), options=opts)
    started = time.time()  # the emulator's clock starts when the view opens the band: after this
    args = ["--port", sim, "--glove", sim + "&device=glove", "--sim-hand", "--out", str(data)]
    server, url = serve_view(args, port)
    opened = time.time()  # and before this
    driver.get(url)
    yield {"driver": driver, "url": url, "started": started, "opened": opened, "data": data, "downloads": downloads}
    driver.quit()
    server.terminate()
    server.wait(timeout=10)


def wait_for(predicate):  # this page's panels take longer to fill: 15 s, polled every 0.2 s
    return wait_for_shown(predicate, timeout=15.0, every=0.2)


READ_BACK = """
const h = window.telefmgHand3d;
if (!h || !h.applied || !h.applied.angles) return null;
return {applied: h.applied, robot: h.robot.bodyPositions(), reached: h.reached.bodyPositions()};
"""


@needs_browser
def test_the_3d_hand_is_posed_from_the_commanded_joints(page):
    from telefmg_view.hand_scene import HandScene

    from teleop.retarget import load_hand, retarget

    driver = page["driver"]
    scene = HandScene(load_hand("allegro"))
    looks = []
    for _ in range(4):
        look = wait_for(lambda: driver.execute_script(READ_BACK))
        if looks and look["applied"]["t"] == looks[-1]["applied"]["t"]:
            time.sleep(0.5)
            continue
        looks.append(look)
        time.sleep(1.0)
    assert len(looks) >= 2
    for look in looks:
        applied = look["applied"]
        commanded = np.array(applied["commanded"])
        # the sinks' own retargeting of the angles the page showed with it (to the state's rounding)
        assert np.allclose(commanded, retarget(np.array(applied["angles"]), scene.hand), atol=1e-3)
        for hand, q in (("robot", commanded), ("reached", np.array(applied["reached"]))):
            want = scene.body_positions(q)  # MuJoCo's forward kinematics
            got = look[hand]
            assert set(got) == set(want)
            worst = max(np.abs(np.array(got[b]) - want[b]).max() for b in want)
            assert worst < 1e-5, (hand, worst)  # metres: the scene graph is the model's tree
    # the hand moves with the gestures, and the simulated one reached joints of its own (it lags the command)
    assert not np.allclose(looks[0]["applied"]["commanded"], looks[-1]["applied"]["commanded"], atol=1e-3)
    reached = np.array(looks[-1]["applied"]["reached"])
    assert np.all(reached >= scene.hand.lower - 0.05) and np.all(reached <= scene.hand.upper + 0.05)
    assert driver.execute_script("return document.querySelector('#hand3d canvas') !== null")
    assert driver.find_element("id", "hand3d-note").text == ""
    assert driver.execute_script("return window.telefmgView.fps") > 1  # it drew the frames it was sent
    # the rest reads the state and the 2-D panels: the hand stops drawing (software WebGL here, most of a
    # core), its scene graph still posed at every update
    driver.execute_script("document.getElementById('show-3d').checked = false;")


@needs_browser
def test_the_angle_plot_holds_the_last_10_s_of_prediction_and_glove(page):
    driver = page["driver"]
    time_left = page["opened"] + 14 - time.time()  # the strip fills 11 s after the stream began
    if time_left > 0:
        time.sleep(time_left)
    got = driver.execute_script(
        "const s = window.telefmgView.strip; return {t: s.t, pred: s.pred, glove: s.glove, "
        "tracking: window.telefmgView.state.tracking, mae: [...document.querySelectorAll('.finger-plot .mae')]"
        ".map((e) => e.textContent), lag: document.getElementById('lag').textContent};"
    )
    t = np.array(got["t"])
    assert 10.5 <= t[-1] - t[0] <= 11.05  # the 10 s drawn and one more second, no more
    rate = min(40, 50)  # a point a frame of the model's 40 Hz stream, at most the view's 50 a second
    assert abs(len(t) - rate * (t[-1] - t[0])) <= 0.1 * rate * 10
    with_both = [i for i, (p, g) in enumerate(zip(got["pred"], got["glove"])) if p and g]
    assert len(with_both) > 0.8 * len(t)  # prediction and glove side by side through the window
    pred = np.array([got["pred"][i] for i in with_both])
    glove = np.array([got["glove"][i] for i in with_both])
    assert np.ptp(glove, 0).max() > 20  # the glove moved (the gestures), and the prediction with it
    assert np.ptp(pred, 0).max() > 10
    # the page's error figures: the mean absolute error of the points it plots, over the window they name
    tracking = got["tracking"]
    t0, t1 = tracking["window"]
    inside = [i for i in with_both if t0 <= t[i] <= t1]
    assert len(inside) > 0.8 * 40 * (t1 - t0) and t1 - t0 > 9
    plotted = np.abs(np.array([got["pred"][i] for i in inside]) - np.array([got["glove"][i] for i in inside]))
    assert np.allclose(tracking["mae"], plotted.mean(0), atol=0.1)  # the state rounds angles to 0.1 deg
    assert all("mean abs error over 10 s" in m for m in got["mae"])
    assert "pose lag" in got["lag"] and "ms" in got["lag"]


@needs_browser
def test_a_loss_injected_on_the_link_is_marked_in_the_sparkline_at_its_time(page):
    driver = page["driver"]
    time_left = page["opened"] + LOSS_AT_S + LOSS_FOR_S + 3 - time.time()
    if time_left > 0:
        time.sleep(time_left)

    def marked():
        return driver.execute_script(
            "const L = window.telefmgView.link, i = L.dropped.findIndex((d, k) => d + L.lost[k] > 0);"
            "if (i < 0) return null;"
            # the "lost on the line" sparkline: its own line lies at 0 along the bottom, the marker shows clear
            "const cv = document.getElementById('spark-lost'), now = window.telefmgView.state.t;"
            "const x = Math.round((L.t[i] - (now - 300)) / 300 * cv.width);"
            "const px = cv.getContext('2d').getImageData(x, 8, 1, 1).data;"
            "return {t: L.t[i], dropped: L.dropped[i], pixel: [...px], text: document.getElementById('last-loss')"
            ".textContent, all: L.dropped.reduce((a, b) => a + b, 0), stats: window.telefmgView.state.link};"
        )

    got = wait_for(marked)
    # the band's clock began between the view's start and its URL: the loss lies LOSS_AT_S after
    # (the point is stamped at the end of its second, and the band reports its drops with its next frames)
    assert page["started"] + LOSS_AT_S - 0.5 <= got["t"] <= page["opened"] + LOSS_AT_S + LOSS_FOR_S + 2.5, got
    assert got["all"] == got["stats"]["device_dropped"] > 0  # every drop the link counted is on the line
    r, g, b, a = got["pixel"]
    assert a > 0 and r > 150 and g < 100 and b < 100  # the red marker drawn at that second, on every sparkline
    assert got["text"].startswith("(last loss")


@needs_browser
def test_a_recording_made_from_the_page_downloads_and_opens_with_h5py(page):
    import h5py

    driver, downloads = page["driver"], page["downloads"]
    time_left = page["opened"] + LOSS_AT_S + LOSS_FOR_S + 2 - time.time()  # after the loss: none in the file
    if time_left > 0:
        time.sleep(time_left)
    field = driver.find_element("id", "rec-path")
    field.clear()
    field.send_keys("to_download.h5")
    driver.find_element("id", "btn-rec-start").click()
    time.sleep(2.0)
    driver.find_element("id", "btn-rec-stop").click()
    link = wait_for(lambda: driver.find_elements("css selector", "#recordings a.download"))[0]
    row = [td.text for td in driver.find_elements("css selector", "#recordings tbody tr:last-child td")]
    assert row[0] == "to_download.h5" and row[1].endswith(" s") and int(row[2]) > 0 and row[3] == "0"
    href = link.get_attribute("href")
    link.click()
    saved = wait_for(lambda: (downloads / "to_download.h5").exists() and downloads / "to_download.h5")
    wait_for(lambda: not list(downloads.glob("*.crdownload")))
    with h5py.File(saved, "r") as f:
        (session,) = [g for g in f.values() if isinstance(g, h5py.Group)]
        assert len(session["band"]["raw"]) == int(row[2])  # the frames the page listed
    with pytest.raises(urllib.error.HTTPError) as refused:  # the link is the page's: not without its token
        urllib.request.urlopen(href.split("?")[0] + "?token=wrong")
    assert refused.value.code == 403
