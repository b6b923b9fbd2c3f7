"""A recording replayed through the firmware core (sim://?replay=): re-recorded, it is the recording,
and every host command runs on it."""

import numpy as np
import pytest

import telefmg
from hil_sim.dataset import generate_dataset, run_session
from telefmg.errors import TeleFMGError
from telefmg.recording.reader import list_sessions, load_session, open_recording

pytestmark = pytest.mark.emulator


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    return generate_dataset(tmp_path_factory.mktemp("replay"), "user2", 1, 1.0, force=True)


@pytest.mark.slow
def test_a_replayed_session_re_records_bit_for_bit(tmp_path):
    recording = generate_dataset(tmp_path, "user2", 1, 10.0, force=True)  # 10 minutes at 40 Hz, band and glove
    with open_recording(recording) as f:
        name = list_sessions(f)[0]
        original = load_session(f, name)
        glove_raw = f[name]["glove/raw"][()]
    n = len(original["raw"])
    assert n == 24000
    band, glove, _, _ = run_session("train", 0, n / 40 / 60, replay=str(recording))
    assert len(band.raw) >= n and np.array_equal(band.raw[:n], original["raw"])
    m = len(glove_raw)
    assert len(glove.raw) >= m and np.array_equal(glove.raw[:m], glove_raw)


def test_host_commands_run_on_a_replay_and_it_loops(recording):
    url = f"sim://?replay={recording}&realtime=0&speed=20&loop=1"
    with telefmg.open(url) as band:
        band.start(40)
        base = band.capture_baseline(40, 4000)  # the recording's own motion: a wide spread allowed
        assert base.valid
        frames = band.read(2000, timeout=30)
        assert len(frames) == 2000 and band.stats.crc_errors == 0


@pytest.mark.parametrize(
    "query, why",
    [
        ("replay=/nonexistent.h5", "no such file"),
        ("speed=2", "goes with replay"),
        ("loop=1", "goes with replay"),
    ],
)
def test_a_bad_replay_is_one_line_naming_the_fix(query, why):
    with pytest.raises(TeleFMGError, match=why):
        telefmg.open(f"sim://?{query}")


def _with_gaps(recording, out, cut):
    """The recording's band stream with the frames at `cut` (a bool mask) taken out: gaps in its seq."""
    from types import SimpleNamespace

    from telefmg.recording.writer import RecordingWriter

    with open_recording(recording) as f:
        s = load_session(f, list_sessions(f)[0])
    keep = ~cut
    fields = ("seq", "t_device_us", "t_host", "flags", "baseline_id", "raw", "calibrated")
    frames = type("Kept", (SimpleNamespace,), {"__len__": lambda self: int(keep.sum())})(
        **{k: np.asarray(s[k])[keep] for k in fields}
    )
    with RecordingWriter(out, force=True, rate_hz=s["rate_hz"]) as w:
        w.write_frames("band", frames)
    return s, keep


def test_a_recordings_gaps_are_replayed_as_drops_where_they_were(recording, tmp_path, capfd):
    cut = np.zeros(2400, bool)
    cut[200:210] = cut[500:503] = True
    original, keep = _with_gaps(recording, tmp_path / "gappy.h5", cut)
    with telefmg.open(f"sim://?replay={tmp_path / 'gappy.h5'}&realtime=0") as band:
        band.start(40)
        got = band.read(700, timeout=60)
        gaps_seen = band.stats.sequence_gaps
    assert (
        "has 2 gap(s) in its frames (seq 199..210, seq 499..503); replayed as dropped frames" in capfd.readouterr().err
    )
    want_seq = (original["seq"] - original["seq"][0])[keep][:700]
    assert np.array_equal(got.seq - got.seq[0], want_seq)  # the same frames missing, in the same places
    assert np.array_equal(got.raw, np.asarray(original["raw"])[keep][:700])  # and the rest as recorded
    assert gaps_seen == 2


def _grid_recording(path, minutes=3.0, rate=9, rows=8, cols=8):
    """A session as the recorder writes one from a 64-cell band at 9 Hz (its INFO as band_info), with its
    glove at the same rate: counts that wander as pressed cells do, every cell its own, after 20 s at rest."""
    from telefmg.driver.frames import Frames
    from telefmg.recording.writer import RecordingWriter

    rng = np.random.default_rng(64)
    n, cells = int(minutes * 60 * rate), rows * cols
    period_us = round(1e6 / rate)
    steps = rng.integers(-40, 41, (n, cells))
    rest = min(20 * rate, n)
    steps[:rest] = rng.integers(-1, 2, (rest, cells))  # a relaxed arm for the baseline first
    raw = np.clip(1500 + np.cumsum(steps, 0), 0, 4095).astype(np.uint16)
    info = {
        "device_kind": "band",
        "grid_shape": [rows, cols],
        "n": cells,
        "rate_min": 1,
        "rate_max": 50,
        "rate_default": rate,
        "sensor_map": [dict(channel=c, bank=255, input=c, row=c // cols, col=c % cols) for c in range(cells)],
    }

    def frames(count, period, values, grid, latency_s):
        t_dev = np.arange(count, dtype=np.int64) * period
        return Frames.of(
            dict(
                seq=np.arange(count, dtype=np.int64),
                t_device_us=t_dev,
                t_host=1.7e9 + t_dev / 1e6 + latency_s,  # the host's clock: each frame read a little after its scan
                t_arrival=1.7e9 + t_dev / 1e6 + latency_s,
                flags=np.zeros(count, np.uint8),
                baseline_id=np.zeros(count, np.uint16),
                raw=values,
                calibrated=values.astype(np.float32),
            ),
            grid,
        )

    glove = np.clip(2000 + np.cumsum(rng.integers(-20, 21, (n, 10)), 0), 0, 4095).astype(np.uint16)
    labels = (glove.astype(np.float32) - 2000) / 20  # the glove's angles at each band frame
    with RecordingWriter(path, force=True, rate_hz=rate, band_info=info, glove_info={"n": 10}) as w:
        w.write_frames("band", frames(n, period_us, raw, (rows, cols), 0.002))
        w.write_frames("glove", frames(n, period_us, glove, (2, 5), 0.005))
        w.write_labels(labels)
    return raw, glove, labels


def test_a_9hz_64_cell_recording_replays_as_its_own_device_and_re_records_bit_for_bit(tmp_path):
    path = tmp_path / "grid64.h5"
    raw, glove_raw, labels = _grid_recording(path)
    with telefmg.open(f"sim://?replay={path}&realtime=0") as band:
        info = band.info
        assert (info.n, info.grid_shape, info.rate_default, info.rate_max) == (64, (8, 8), 9, 50)
        assert [s.input for s in info.sensors] == list(range(64))
        band.start(9)
        assert len(band.read(20, timeout=30).raw[0]) == 64
    band_frames, glove_frames, angles, _ = run_session("train", 0, len(raw) / 9 / 60, rate_hz=9, replay=str(path))
    n = len(raw)
    assert band_frames.grid_shape == (8, 8)
    assert len(band_frames.raw) >= n and np.array_equal(band_frames.raw[:n], raw)
    assert np.array_equal(angles[:n], labels)  # the virtual hand holds the recorded labels, frame for frame
    m = len(glove_raw)
    assert len(glove_frames.raw) >= m and np.array_equal(glove_frames.raw[:m], glove_raw)


@pytest.mark.parametrize(
    "shape, why",
    [
        ((9, 9), "81 channels are more than the firmware core's 64"),
        ((2, 3), None),
    ],
)
def test_a_replay_the_core_cannot_be_is_one_line(tmp_path, shape, why):
    path = tmp_path / "odd.h5"
    _grid_recording(path, minutes=0.2, rows=shape[0], cols=shape[1])
    if why is None:  # a small grid replays too
        with telefmg.open(f"sim://?replay={path}&realtime=0") as band:
            assert band.info.grid_shape == shape
        return
    with pytest.raises(TeleFMGError, match=why):
        telefmg.open(f"sim://?replay={path}&realtime=0")


def _import_grid60(tmp_path, out):
    """A 60-cell 9 Hz grid of 12-bit counts with finger-press labels in N, its clock in ms to 0.1 (so its
    frames sit a little off the scan grid), imported; returns its counts."""
    import subprocess
    import sys

    from import_shapes import write_csv

    rng = np.random.default_rng(60)
    n = 400
    counts = np.clip(1200 + np.cumsum(rng.integers(-30, 31, (n, 60)), 0), 0, 4095)
    press = np.round(rng.uniform(0, 5, (n, 5)), 3)
    rows = [[f"{k * 1000 / 9:.1f}", *counts[k], *press[k]] for k in range(n)]
    header = ["time_ms", *(f"cell{i}" for i in range(60)), *(f"press_{i}" for i in range(5))]
    write_csv(tmp_path / "in" / "p1.csv", header, rows)
    args = ["import", str(tmp_path / "in"), "--out", str(out), "--sensors", "cell0..cell59", "--grid", "6x10"]
    args += ["--labels", "press_*", "--label-units", "N", "--time", "time_ms", "--time-unit", "ms"]
    r = subprocess.run([sys.executable, "-m", "telefmg.cli", *args], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return counts


def test_an_imported_60_cell_9hz_grid_of_counts_replays_frame_for_frame(tmp_path):
    out = tmp_path / "grid60.h5"
    counts = _import_grid60(tmp_path, out)
    with telefmg.open(f"sim://?replay={out}&realtime=0") as band:
        assert (band.info.n, band.info.grid_shape, band.info.rate_default) == (60, (6, 10), 9)
        band.start(9)
        got = band.read(len(counts), timeout=60)
    assert np.array_equal(got.raw, counts.astype(np.uint16))


def test_an_import_of_values_that_are_not_counts_is_refused_naming_the_fix(tmp_path):
    out = tmp_path / "grid60.h5"
    _import_grid60(tmp_path, out)
    import h5py

    with h5py.File(out, "r+") as f:
        name = next(iter(f))
        f[f"{name}/band/raw"][0, 0] += 0.5  # a force in N, not an ADC count
    with pytest.raises(TeleFMGError, match=r"are not 12-bit ADC counts.*import counts \(0\.\.4095\)"):
        telefmg.open(f"sim://?replay={out}&realtime=0")
