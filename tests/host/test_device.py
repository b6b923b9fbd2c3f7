"""The driver's parts: open() builds a Band or Glove after the handshake, typed info, listeners and
read() together, a failing listener reaches the caller, the stream decoder is reusable on its own."""

import time

import numpy as np
import pytest

import telefmg
from telefmg import Band, DeviceInfo, ErrorCode, Glove, TeleFMGError
from telefmg.driver.byte_decoding import FrameAssembler, StreamDecoder
from telefmg.driver.timesync import ClockSync
from telefmg.protocol import DeviceKind, LinkKind, MsgType, encode_frame

pytestmark = pytest.mark.emulator  # opens sim:// ports


def test_open_returns_the_class_the_handshake_found():
    with telefmg.open("sim://?seed=2") as band, telefmg.open("sim://?seed=2&device=glove") as glove:
        assert type(band) is Band and type(glove) is Glove
        assert isinstance(band.info, DeviceInfo) and band.info.device_kind is DeviceKind.BAND
        assert band.info.link is LinkKind.USB and band.info.firmware_version == (1, 0, 0)
        assert glove.info.grid_shape == (2, 5) and glove.info.sensors[0].row == 0


def test_listeners_and_read_work_together():
    seen = []
    with telefmg.open("sim://?seed=2") as band:
        band.add_listener(lambda frames: seen.append(len(frames)))
        band.start(200)
        frames = band.read(100, timeout=5)  # would block forever if listeners took the frames away
        band.stop()
    assert len(frames) == 100 and sum(seen) >= 100


def test_a_failing_listener_stops_the_reader_and_reaches_the_caller():
    def broken(frames):
        raise ValueError("listener bug")

    with telefmg.open("sim://?seed=2") as band:
        band.add_listener(broken)
        band.start(100)
        with pytest.raises(TeleFMGError) as e:
            band.read(1000, timeout=5)
    assert e.value.code == ErrorCode.STREAM_FAILED and "ValueError: listener bug" in str(e.value)


def test_an_unbuffered_device_says_how_to_read():
    with telefmg.open("sim://?seed=2", buffer_s=0) as band:
        with pytest.raises(TeleFMGError, match="buffer_s=0"):
            band.read(1, timeout=0.1)


def _data(seq, baseline_id=0, flags=0, raw=100):
    return encode_frame(
        MsgType.DATA,
        {
            "seq": seq,
            "t_us": seq * 10_000,
            "flags": flags,
            "baseline_id": baseline_id,
            "dropped": 0,
            "n": 28,
            "raw": [raw] * 28,
        },
    )


def test_the_stream_decoder_and_assembler_run_without_a_device():
    stream = b"".join(_data(s) for s in range(5)) + b"".join(_data(s) for s in range(7, 10))
    decoder, assembler = StreamDecoder(28), FrameAssembler((4, 7), t0_epoch=1000.0)
    parts = []
    for i in range(0, len(stream), 13):  # any chunking
        d = decoder.feed(stream[i : i + 13])
        if len(d.batch):
            parts.append(assembler.build(d.batch)[0])
    frames = telefmg.Frames.concat(parts, 28)
    assert frames.seq.tolist() == [0, 1, 2, 3, 4, 7, 8, 9]
    assert assembler.stats.frames_lost == 2 and assembler.stats.sequence_gaps == 1
    assert np.allclose(frames.t_host, 1000.0 + frames.t_device_us / 1e6)


def test_a_frame_with_an_unknown_baseline_asks_for_it():
    decoder, assembler = StreamDecoder(28), FrameAssembler((4, 7))
    d = decoder.feed(_data(0, baseline_id=3, flags=4))
    frames, missing = assembler.build(d.batch, 0.0)
    assert missing == {3} and frames.calibrated[0, 0] == 100  # nothing known to subtract yet


def test_clock_sync_reset_keeps_its_settings():
    c = ClockSync(window_s=10.0, max_points=64, refit_s=0.5)
    c.update(np.array([0.0, 1.0]), np.array([5.0, 6.0]))
    c.reset()
    assert (c.window_s, c.max_points, c.refit_s, c.intercept) == (10.0, 64, 0.5, None)


def test_a_model_that_fails_mid_stream_stops_inference_with_its_error():
    from telefmg.inference.live import StreamingInference

    class Broken:
        warming_up = False

        def step(self, frame):
            raise RuntimeError("shape mismatch inside the model")

    with telefmg.open("sim://?seed=2&minutes=1", low_latency=True) as band:
        band.start(100)
        with pytest.raises(TeleFMGError) as e:
            StreamingInference(band, Broken()).run(duration_s=5)
    assert e.value.code == ErrorCode.STREAM_FAILED and "shape mismatch" in str(e.value)


@pytest.mark.parametrize("low_latency", [True, False])
def test_streaming_calls_on_idle_only_when_frames_are_overdue(low_latency):
    # a healthy 40 Hz stream has a frame every 25 ms: "idle" (the hold/ease rules) must not fire
    # between frames, or the hand gets pose-less commands interleaved with live ones. Checked against
    # when frames really came, so a loaded machine's stalls (real gaps) do not fail it.
    from telefmg.inference.live import StreamingInference

    steps: list[float] = []

    class Echo:
        warming_up = False

        def step(self, frame):
            steps.append(time.monotonic())
            return np.zeros(10, np.float32)

    idle: list[float] = []
    with telefmg.open("sim://?seed=2&minutes=1", low_latency=low_latency) as band:
        band.start(40)
        overdue_s = 2.5 / 40 + band.batching_s
        steps.append(time.monotonic())  # the run counts from its start until a first frame
        log = StreamingInference(band, Echo()).run(duration_s=2, on_idle=lambda: idle.append(time.monotonic()))
    assert len(log.seq) >= 60
    for t in idle:
        before = [s for s in steps if s <= t]
        assert t - before[-1] > overdue_s - 1e-3, f"on_idle fired {t - before[-1]:.3f} s after a frame"
    assert len(idle) < 20, f"on_idle fired {len(idle)} times in 2 s of streaming"


def test_streaming_stops_at_the_frame_count_asked_even_mid_batch():
    # the reader hands frames on in batches; `infer --count 5` must print 5 lines, not the whole batch
    from telefmg.inference.live import StreamingInference

    class Echo:
        warming_up = False

        def step(self, frame):
            return np.zeros(10, np.float32)

    seen = []
    with telefmg.open("sim://?seed=2&minutes=1") as band:
        band.start(band.info.rate_max)
        log = StreamingInference(band, Echo()).run(frames=7, on_frame=lambda f, i, a: seen.append(i))
    assert len(seen) == 7 and len(log.seq) == 7


def test_a_command_after_the_reader_stopped_says_why_at_once():
    import time

    def broken(frames):
        raise ValueError("listener bug")

    with telefmg.open("sim://?seed=2&minutes=1") as band:
        band.add_listener(broken)
        band.start(100)
        deadline = time.monotonic() + 5
        while band._reader.error is None and time.monotonic() < deadline:
            time.sleep(0.01)
        t0 = time.monotonic()
        with pytest.raises(TeleFMGError) as e:
            band.device_stats()
        assert e.value.code == ErrorCode.STREAM_FAILED and time.monotonic() - t0 < 0.5
