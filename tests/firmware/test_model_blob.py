"""The band's own model: `telefmg export --on-device` writes the blob, the firmware core (built for the
host by `make native`) runs it, and its angles match the ONNX step model the host runs."""

import json
import subprocess
import sys
import zlib
from importlib import resources

import numpy as np
import pytest

from hil_sim.dataset import run_session
from hil_sim.native_model import NativeModel
from model_export.config import ModelConfig
from model_export.device_blob import blob_from_model, blob_from_step_onnx
from model_export.export import export_onnx
from model_export.tcn import TCN
from telefmg.inference import make_runner
from telefmg.protocol.model_blob import BlobError, parse_blob

STEP_ONNX = resources.files("telefmg") / "assets" / "tcn_demo.step.onnx"
DEMO_PT = resources.files("model_export") / "assets" / "tcn_demo.pt"
MAX_DEG = 0.05  # ondevice_vs_onnx_max_deg's target (float32)
MAX_INT8_DEG = 0.5  # int8 is shipped only within this of float


def onnx_steps(path, frames: np.ndarray) -> np.ndarray:
    """The host's own streaming runner over the frames, from zero history."""
    runner = make_runner(path)
    return np.array([runner.step(f) for f in frames.astype(np.float32)])


@pytest.fixture(scope="module")
def protocol_frames():
    """10,000 calibrated frames of the emulator's protocol (4 min 10 s at 40 Hz)."""
    band, _, _, _ = run_session("train", 3, 10000 / 40 / 60)
    return band.calibrated.reshape(-1, 4, 7)[:10000]


def test_the_shipped_model_on_the_core_matches_onnx_over_10000_protocol_frames(protocol_frames):
    reference = onnx_steps(STEP_ONNX, protocol_frames)
    for blob in (blob_from_step_onnx(STEP_ONNX, "float32"), blob_from_model(_demo(), "float32")):
        got = NativeModel(blob).run(protocol_frames)
        worst = float(np.abs(got - reference).max())
        print(
            f"\ncore vs ONNX over {len(got)} frames: max {worst:.2e} deg (angles up to {np.abs(reference).max():.0f})"
        )
        assert worst <= MAX_DEG


def test_the_int8_blob_is_a_quarter_of_the_size_and_within_half_a_degree_of_onnx(protocol_frames):
    reference = onnx_steps(STEP_ONNX, protocol_frames)
    int8, float32 = blob_from_step_onnx(STEP_ONNX), blob_from_step_onnx(STEP_ONNX, "float32")
    shape, arrays = parse_blob(int8)
    assert shape.weight_type == "int8" and arrays["proj.weight"].dtype == np.int8
    assert len(int8) < 0.3 * len(float32)
    err = np.abs(NativeModel(int8).run(protocol_frames) - reference)
    print(f"\nint8 core vs ONNX over {len(err)} frames: max {err.max():.3f} deg, mean {err.mean():.4f}")
    assert err.max() <= MAX_INT8_DEG
    # not an offset: a scale or zero-point slip moves every frame by degrees, rounding by hundredths
    # (0.050 deg for the model shipped without a lead, 0.058 for the 50 ms one)
    assert err.mean() < 0.2 * MAX_INT8_DEG


def test_the_int8_rows_widened_at_bind_give_the_same_angles_and_fit_the_bands_arena(protocol_frames):
    """An arena with room widens the int8 matrices to int16 once (fewer instructions a step); the angles
    are the same bits, and the shipped model has that room on the Teensy and in the emulator."""
    import re
    from pathlib import Path

    blob = blob_from_step_onnx(STEP_ONNX)
    in_place, widened = NativeModel(blob), NativeModel(blob, widen=True)
    assert not in_place.widened and widened.widened
    frames = protocol_frames[:2000]
    assert np.array_equal(in_place.run(frames), widened.run(frames))
    firmware = Path(__file__).resolve().parents[2] / "firmware"
    arena = re.search(r"kBandModelArenaFloats = (\d+);", (firmware / "core" / "model_slot.hpp").read_text())
    assert arena and widened.fast_arena_floats <= int(arena.group(1))
    for port in ("teensy41/main.cpp", "native/sim_api.cpp"):  # both attach the core's one figure
        assert "tf::kBandModelArenaFloats" in (firmware / "ports" / port).read_text(), port


def _demo():
    from model_export.trained import TrainedModel

    return TrainedModel.load(DEMO_PT)


def test_a_64_cell_grid_runs_on_the_core_as_in_onnx(tmp_path):
    cfg = ModelConfig(grid_rows=8, grid_cols=8, conv_channels=4, tcn_channels=16, dilations=(1, 3))
    net = TCN(cfg).eval()
    rng = np.random.default_rng(1)
    for m in net.modules():  # batch norms as training leaves them, so the folding is tested
        if hasattr(m, "running_var") and m.running_var is not None:
            m.running_mean.copy_(torch_tensor(rng.normal(0, 0.5, m.running_mean.shape)))
            m.running_var.copy_(torch_tensor(rng.uniform(0.5, 2, m.running_var.shape)))
    norm = {
        "x_mean": rng.normal(50, 10, 64),
        "x_std": rng.uniform(20, 80, 64),
        "y_mean": np.zeros(10),
        "y_std": np.ones(10) * 30,
    }
    path = export_onnx(net, cfg, norm, tmp_path, 9.0, "test", "grid64")["step"]
    frames = rng.normal(60, 40, (300, 8, 8)).astype(np.float32)
    reference = onnx_steps(path, frames)
    for weights, limit in (("float32", MAX_DEG), ("int8", MAX_INT8_DEG)):
        blob = blob_from_step_onnx(path, weights)
        shape, _ = parse_blob(blob)
        assert (shape.rows, shape.cols, shape.gap_rows, shape.rate_hz) == (8, 8, 0, 9.0)
        assert np.abs(NativeModel(blob).run(frames) - reference).max() <= limit


def torch_tensor(a):
    import torch

    return torch.as_tensor(a, dtype=torch.float32)


def _reseal(data: bytearray) -> bytes:
    data[-4:] = zlib.crc32(bytes(data[:-4])).to_bytes(4, "little")
    return bytes(data)


@pytest.mark.parametrize(
    "damage, reason",
    [
        (lambda b: b[:-10], "too_short"),
        (lambda b: b"XMGM" + b[4:], "bad_magic"),
        (lambda b: _reseal(bytearray(b[:4] + b"\x02" + b[5:])), "bad_version"),
        (lambda b: b[:5000] + bytes([b[5000] ^ 1]) + b[5001:], "bad_crc"),
        (lambda b: _reseal(bytearray(b[:36] + b"\x05" + b[37:])), "bad_shape"),  # 5 outputs, sized for 10
    ],
)
def test_a_damaged_blob_is_refused_by_the_core_and_the_host_alike(damage, reason):
    bad = damage(blob_from_step_onnx(STEP_ONNX))
    with pytest.raises(BlobError, match=reason):
        NativeModel(bad)
    with pytest.raises(BlobError):
        parse_blob(bad)


def test_export_on_device_writes_the_blob_and_refuses_what_the_band_cannot_run(tmp_path):
    def telefmg(*args):
        return subprocess.run([sys.executable, "-m", "telefmg.cli", *args], capture_output=True, text=True)

    r = telefmg("export", "--on-device", "--model", str(DEMO_PT), "--out", str(tmp_path / "demo.fmgm"))
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    data = (tmp_path / "demo.fmgm").read_bytes()
    shape, _ = parse_blob(data)
    assert info["bytes"] == len(data) and info["model_id"] == f"{shape.model_id:08x}"
    assert (shape.rows, shape.cols, shape.gap_rows, shape.kernel, shape.dilations) == (4, 7, 3, 10, (1, 2, 4))
    assert info["weights"] == shape.weight_type == "int8"
    r = telefmg("export", "--on-device", "--weights", "float32", "--model", str(DEMO_PT), "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert parse_blob((tmp_path / "model.fmgm").read_bytes())[0].weight_type == "float32"
    window = resources.files("telefmg") / "assets" / "tcn_demo.window.onnx"
    r = telefmg("export", "--on-device", "--model", str(window), "--out", str(tmp_path / "w.fmgm"))
    assert r.returncode == 2 and "not a TeleFMG streaming step model" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "w.fmgm").exists()
    r = telefmg("export", "--on-device", "--model", str(tmp_path / "none.pt"), "--out", str(tmp_path / "n.fmgm"))
    assert r.returncode == 2 and "no such model file" in r.stderr


def test_the_band_takes_a_feature_aligned_model_and_refuses_one_the_host_must_adapt(tmp_path):
    import onnx

    from model_export.data import Session
    from model_export.trained import TrainedModel

    rng = np.random.default_rng(2)
    sessions = [
        Session(f"d{k}", "u", rng.normal(300, 80, (3000, 4, 7)).astype(np.float32), rng.normal(30, 20, (3000, 10)))
        for k in range(2)
    ]
    step = TrainedModel.new("tcn", sessions, seed=0, adaptation="coral").export(tmp_path, "m")["step"]
    frames = sessions[0].x[:200]
    assert (
        np.abs(NativeModel(blob_from_step_onnx(step, "float32")).run(frames) - onnx_steps(step, frames)).max()
        <= MAX_DEG
    )
    for kind in ("donning", "film"):  # the same graph, marked as one the host standardises per donning
        m = onnx.load(str(step))
        (entry,) = [p for p in m.metadata_props if p.key == "adaptation"]
        entry.value = json.dumps({"kind": kind, "seconds": 60.0})
        onnx.save(m, str(tmp_path / f"{kind}.step.onnx"))
        with pytest.raises(BlobError, match="adapts to each donning on the host"):
            blob_from_step_onnx(tmp_path / f"{kind}.step.onnx")
