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
