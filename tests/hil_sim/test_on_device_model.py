"""The band runs the TCN itself (the emulator runs the same core): a blob uploaded over the wire,
committed, named in INFO, its ANGLES beside DATA equal to the host's ONNX step model, and every
refusal named while the band keeps streaming."""

import time
from importlib import resources

import numpy as np
import pytest

import telefmg
from hil_sim.simulator import SimConfig, Simulator
from model_export.device_blob import blob_from_step_onnx
from telefmg.errors import TeleFMGError
from telefmg.inference import make_runner
from telefmg.protocol import MsgType, NakCode, encode_frame
from telefmg.protocol.model_blob import with_rate

pytestmark = pytest.mark.emulator

STEP_ONNX = resources.files("telefmg") / "assets" / "tcn_demo.step.onnx"


@pytest.fixture(scope="module")
def blob():
    return blob_from_step_onnx(STEP_ONNX, "float32")  # the wire carries what the float step computes


def test_an_uploaded_model_streams_angles_equal_to_the_onnx_step_model(blob):
    with Simulator(SimConfig(seed=4, glove=False)) as sim, telefmg.open(sim.port("band"), timeout=3) as band:
        assert band.info.model_id == 0 and band.info.model_capacity >= len(blob)
        with pytest.raises(TeleFMGError, match="no model"):
            band.set_output(data=True, angles=True)
        model_id = band.upload_model(blob)
        assert model_id == int.from_bytes(blob[12:16], "little") == band.info.model_id
        band.set_output(data=True, angles=True)
        band.start(40)
        frames = band.read(200, timeout=15)
        angles = band.read_angles(10**6, timeout=0.5)
        band.stop()
    both = np.intersect1d(frames.seq, angles.seq)
    assert len(both) >= 190 and (angles.model_id == model_id).all()
    # the host's step model over the same calibrated frames, from the stream's first frame
    first = int(min(frames.seq.min(), angles.seq.min()))
    assert frames.seq[0] == first  # the host saw the stream from its start, as the band's model did
    runner = make_runner(STEP_ONNX)
    host = np.array([runner.step(f) for f in frames.calibrated])
    mine = angles.angles[np.isin(angles.seq, both)]
    theirs = host[np.isin(frames.seq, both)]
    assert np.abs(mine - theirs).max() <= 0.006  # hundredths of a degree on the wire


def test_after_an_unplug_the_band_gets_its_model_and_output_back_and_sends_angles_again():
    # an unplug power-cycles the band: the uploaded model (in its RAM) and the output are gone; the
    # driver's reconnect sends both again before it restarts the stream
    blob = (resources.files("telefmg") / "assets" / "tcn_demo.fmgm").read_bytes()  # int8: a short upload
    with telefmg.open("sim://?seed=7&faults=disconnect=5:1", reconnect=True, timeout=3) as band:
        model_id = band.upload_model(blob)
        band.set_output(data=False, angles=True)
        band.start(40)
        before = band.read_angles(40, timeout=5)
        deadline = time.monotonic() + 15
        while band.stats.reconnects == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        band.read_angles(10**6, timeout=0.2)  # what came before the unplug
        after = band.read_angles(80, timeout=10)
        info = band.info
    assert len(before) == 40 and band.stats.reconnects == 1
    assert len(after) == 80 and (after.model_id == model_id).all() and after.seq[0] < 40  # a fresh band's count
    assert info.model_id == model_id and info.output == 2 and band.stats.frames == 0  # ANGLES only, as asked


def _nak(band, msg_type, fields=None) -> dict:
    try:
        band.channel.request(msg_type, fields)
    except TeleFMGError as e:
        return dict(e.nak.fields)
    raise AssertionError(f"{msg_type.name} was accepted")


def test_every_refusal_is_named_and_the_band_keeps_streaming(blob):
    with Simulator(SimConfig(seed=5, glove=False)) as sim, telefmg.open(sim.port("band"), timeout=3) as band:
        band.start(40)
        before = band.read(40, timeout=5)
        # a chunk damaged on the line: the frame's CRC catches it, the band asks for nothing, the host resends
        band.channel.request(MsgType.MODEL_BEGIN, {"total_bytes": len(blob)})
        good = encode_frame(MsgType.MODEL_CHUNK, {"offset": 0, "data": blob[:240]})
        bad = bytearray(good)
        bad[20] ^= 0x40
        band.link.write(bytes(bad))
        assert band.channel.request(MsgType.MODEL_CHUNK, {"offset": 0, "data": blob[:240]})["value"] == 240
        # out of order
        nak = _nak(band, MsgType.MODEL_CHUNK, {"offset": 4800, "data": blob[4800:5040]})
        assert nak["code"] == NakCode.OUT_OF_RANGE and nak["detail"] == 240
        # a blob damaged before it was sent: the band's CRC-32 check refuses it at commit
        damaged = bytearray(blob)
        damaged[5000] ^= 1
        with pytest.raises(TeleFMGError, match="bad_crc"):
            band.upload_model(bytes(damaged))
        # too large for the upload area
        nak = _nak(band, MsgType.MODEL_BEGIN, {"total_bytes": band.info.model_capacity + 1})
        assert nak["code"] == NakCode.MODEL_TOO_LARGE and nak["detail"] == band.info.model_capacity
        # a model for another grid
        grid64 = _grid64_blob()
        with pytest.raises(TeleFMGError, match="8x8 grid"):
            band.upload_model(grid64)
        assert band.info.model_id == 0
        # a good one, then a stream at a rate it was not trained for
        band.upload_model(blob)
        band.stop()
        band.set_output(data=False, angles=True)
        with pytest.raises(TeleFMGError, match="runs at 40 Hz"):
            band.start(50)
        band.set_output(data=True, angles=False)
        band.start(40)
        after = band.read(40, timeout=5)
        stats = band.device_stats()
    assert len(before) == 40 and len(after) == 40
    assert band.stats.frames_lost == 0 and stats["frames_dropped"] == 0


def _grid64_blob() -> bytes:
    from telefmg.protocol.model_blob import BlobShape, pack_blob, payload_layout

    shape = BlobShape(8, 8, 0, 2, 8, 3, (1,), 10, 40.0)
    rng = np.random.default_rng(0)
    return pack_blob(shape, {n: rng.normal(0, 0.1, d) for n, d in payload_layout(shape)})


def test_bluetooth_budgets_angles_at_over_200_hz_where_data_stops_at_138(blob):
    """What the band's link budget allows (INFO, and a START it accepts); the rate carried with 0 dropped
    is a benchmark figure (ondevice_bt_max_hz), not timed here."""
    with Simulator(SimConfig(seed=6, faults="throttle=bt", glove=False)) as sim:
        with telefmg.open(sim.port("band"), timeout=3) as band:
            assert band.info.rate_link_max == 138  # DATA: 75 bytes a frame
            band.upload_model(with_rate(blob, 250))
            band.set_output(data=False, angles=True)
            assert band.info.rate_link_max == 272  # ANGLES: 38 bytes a frame
            assert band.start(250) == 250
            assert len(band.read_angles(50, timeout=5)) == 50
            band.stop()
            band.set_output(data=True, angles=True)
            with pytest.raises(TeleFMGError):
                band.start(250)  # both would not fit the link


def test_infer_on_device_prints_the_bands_own_angles_from_a_model_in_its_flash(blob, tmp_path):
    import json
    import subprocess
    import sys

    path = tmp_path / "demo.fmgm"
    path.write_bytes(blob)
    cmd = [sys.executable, "-m", "telefmg.cli", "infer", "--on-device", "--baseline-frames", "0", "--count", "80"]
    r = subprocess.run(cmd + ["--format", "jsonl", "--port", f"sim://?model={path}"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in r.stdout.splitlines()]
    assert len(rows) == 80 and all(row["on_device"] for row in rows)
    assert [row["seq"] for row in rows] == list(range(80))
    assert json.loads(r.stderr.strip().splitlines()[-1]) == {"on_device": True, "frames_lost": 0}
    # no model in the band: said, with the way to give it one
    r = subprocess.run(cmd + ["--port", "sim://"], capture_output=True, text=True)
    assert r.returncode == 2 and "upload-model" in r.stderr and "Traceback" not in r.stderr


def test_teleop_on_device_drives_the_hand_from_the_bands_angles(blob, tmp_path):
    import json
    import subprocess
    import sys

    path = tmp_path / "demo.fmgm"
    path.write_bytes(blob)
    cmd = [sys.executable, "-m", "telefmg.cli", "teleop", "--on-device", "--baseline-frames", "40", "--duration", "4"]
    cmd += ["--hand", "allegro", "--sink", "udp://127.0.0.1:9", "--port", f"sim://?model={path}"]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stderr.strip().splitlines()[-1])
    # 4 s at 40 Hz: about 160 frames, the first 60 warming up (no command), then the wind-down's
    assert summary["on_device"] and summary["frames_lost"] == 0 and summary["commands"] >= 80
    # each of the band's frames goes on as it arrives: none waits for a batch, none left from the baseline
    assert summary["latency"]["p99_ms"] < 20
