"""LibEMG from PyPI reads the band through telefmg's streamer (its own shared-memory form): the frames
its OnlineDataHandler holds are the driver's, value for value and in order; a LibEMG regressor fitted
on a recording through the offline adapter runs online on sim://. Run in the LibEMG venv
(`make test-libemg`: LibEMG pins numpy<2)."""

from __future__ import annotations

import socket
import time

import numpy as np
import pytest

libemg = pytest.importorskip("libemg", reason="LibEMG's own venv: make test-libemg")

import telefmg  # noqa: E402
from telefmg.recording.libemg import offline_data_handler, telefmg_streamer  # noqa: E402

FRAMES = 2000


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    from hil_sim.dataset import generate_dataset

    # two 1-minute sessions, band and glove
    return generate_dataset(tmp_path_factory.mktemp("libemg"), "train", 2, 1.0, force=True)


def test_libemg_frames_equal_the_drivers(recording):
    # a replay runs from the band's first streamed scan, so every reader gets the same frames (the
    # emulator's own forearm moves on its own clock, which START meets wherever it arrives)
    url = f"sim://?replay={recording}&realtime=0"
    with telefmg.open(url) as band:
        band.start(40)
        driver = band.read(FRAMES, timeout=120)
    assert len(driver) == FRAMES
    items = [["emg", (FRAMES, 28), np.double], ["emg_count", (1, 1), np.int32]]
    streamer, items = telefmg_streamer(url, items, rate_hz=40, baseline=False, max_frames=FRAMES)
    try:
        odh = libemg.data_handler.OnlineDataHandler(items)
        deadline = time.monotonic() + 120
        while odh.get_data()[1]["emg"][0, 0] < FRAMES and time.monotonic() < deadline:
            time.sleep(0.2)
        data, count = odh.get_data()
    finally:
        streamer.stop()
    assert int(count["emg"][0, 0]) == FRAMES
    read = data["emg"][::-1]  # LibEMG keeps the newest frame first
    differences = int((read != driver.calibrated.astype(np.float64)).sum())
    assert differences == 0  # libemg_frames_equal: 0 differences over 2,000 frames


def test_a_libemg_regressor_fitted_on_a_recording_runs_online_on_sim(recording):
    odh = offline_data_handler(recording)
    assert len(odh.data) == 2 and odh.data[0].shape[1] == 28 and odh.labels[0].shape[1] == 10
    windows, meta = odh.parse_windows(20, 5, metadata_operations={"labels": "last_sample"})
    fe = libemg.feature_extractor.FeatureExtractor()
    features = fe.extract_features(["MAV"], windows, array=True)
    assert features.shape == (len(windows), 28) and meta["labels"].shape == (len(windows), 10)
    regressor = libemg.emg_predictor.EMGRegressor("LR")
    regressor.fit(feature_dictionary={"training_features": features, "training_labels": meta["labels"]})

    listener = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    listener.bind(("127.0.0.1", 0))
    listener.settimeout(1.0)
    streamer, items = telefmg_streamer("sim://")  # real time, baseline first, as a user would run it
    online = None
    try:
        odh_live = libemg.data_handler.OnlineDataHandler(items)
        online = libemg.emg_predictor.OnlineEMGRegressor(
            regressor, 20, 5, odh_live, ["MAV"], port=listener.getsockname()[1], std_out=False
        )
        online.run(block=False)
        got, deadline = [], time.monotonic() + 60
        while len(got) < 10 and time.monotonic() < deadline:
            try:
                got.append(listener.recv(4096).decode())
            except TimeoutError:
                continue
    finally:
        if online is not None:
            online.stop_running()
        streamer.stop()
        listener.close()
    assert len(got) >= 10  # one prediction every 5 frames of the live band
    angles = [np.array(m.strip().rsplit(" ", 1)[0].strip("[]").split(), float) for m in got]
    assert all(a.shape == (10,) and np.isfinite(a).all() for a in angles)
    assert np.ptp(np.array(angles), axis=0).max() > 0  # they follow the live frames


def test_a_band_that_cannot_stream_is_an_error_in_the_caller_not_a_silent_process():
    with pytest.raises(telefmg.TeleFMGError, match="the LibEMG streamer stopped: .*nonexistent"):
        telefmg_streamer("/dev/nonexistent-band")
