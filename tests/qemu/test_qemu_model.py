"""The band's own model as Cortex-M7 code under QEMU: the same angles as the ONNX step model over
10,000 frames of the emulator's protocol, and the instructions a step costs (`make qemu-test`)."""

import shutil
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from hil_sim.dataset import run_session
from hil_sim.qemu_model import KNOWN_LOOP_INSTRUCTIONS, run_on_m7
from model_export.device_blob import blob_from_step_onnx
from telefmg.inference import make_runner

IMAGE = Path(__file__).resolve().parents[2] / "build" / "qemu" / "model.elf"
STEP_ONNX = resources.files("telefmg") / "assets" / "tcn_demo.step.onnx"

pytestmark = [
    pytest.mark.qemu,
    pytest.mark.skipif(
        shutil.which("qemu-system-arm") is None or not IMAGE.exists(),
        reason="needs qemu-system-arm and build/qemu/model.elf from `make qemu-images`",
    ),
]


def test_the_shipped_model_on_the_m7_matches_onnx_over_10000_protocol_frames():
    band, _, _, _ = run_session("train", 3, 10000 / 40 / 60)
    frames = band.calibrated[:10000].reshape(-1, 4, 7)
    runner = make_runner(STEP_ONNX)
    reference = [runner.step(f) for f in frames]
    run = run_on_m7(IMAGE, blob_from_step_onnx(STEP_ONNX, "float32"), frames)
    worst = float(np.abs(run.angles - np.array(reference)).max())
    print(
        f"\nCortex-M7 vs ONNX over {len(frames)} frames: max {worst:.2e} deg; instructions a step: mean "
        f"{run.instructions_mean}, min {run.instructions_min}, max {run.instructions_max}"
    )
    assert worst <= 0.05
    # the counter is right: a loop of known length reads as its length (one SysTick tick = 40 instructions)
    assert abs(run.known_loop_counted - KNOWN_LOOP_INSTRUCTIONS) <= 40
    # every step costs the same: no data-dependent path, nothing that grows with time
    assert run.instructions_max - run.instructions_min <= 200


def test_the_int8_model_on_the_m7_is_the_native_cores_int8_model():
    """SMLAD on the M7, its portable C++ twin on the host: the same integers, so the same angles but for
    the float rounding around them."""
    from hil_sim.native_model import NativeModel

    band, _, _, _ = run_session("train", 3, 2000 / 40 / 60)
    frames = band.calibrated[:2000].reshape(-1, 4, 7)
    blob = blob_from_step_onnx(STEP_ONNX, "int8")
    run = run_on_m7(IMAGE, blob, frames)
    native = NativeModel(blob).run(frames)
    print(f"\nint8 on the M7: {run.instructions_mean} instructions a step")
    assert np.abs(run.angles - native).max() <= 0.01
    assert run.instructions_max - run.instructions_min <= 200
