"""The firmware core's TCN step as Cortex-M7 code under QEMU (build/qemu/model.elf, `make qemu-images`):
a blob and frames in, angles and the instructions of each step out (firmware/ports/qemu_m7/model_main.cpp)."""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["M7Run", "run_on_m7", "KNOWN_LOOP_INSTRUCTIONS"]

KNOWN_LOOP_INSTRUCTIONS = 200000  # model_main.cpp's check loop: 100,000 x (subs, bne)


@dataclass
class M7Run:
    angles: np.ndarray  # (frames, outputs) degrees
    instructions_mean: int
    instructions_min: int
    instructions_max: int
    known_loop_counted: int  # what the counter read for KNOWN_LOOP_INSTRUCTIONS


def run_on_m7(image: str | Path, blob: bytes, frames: np.ndarray, timeout_s: float = 300) -> M7Run:
    if shutil.which("qemu-system-arm") is None:
        raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, "qemu-system-arm not found: apt-get install qemu-system-arm")
    if not Path(image).is_file():
        raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, f"{image} missing: run `make qemu-images`")
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        (d / "model.fmgm").write_bytes(blob)
        np.ascontiguousarray(frames, dtype="<f4").reshape(len(frames), -1).tofile(d / "frames.f32")
        cmd = ["qemu-system-arm", "-M", "mps2-an500", "-nographic", "-monitor", "none", "-serial", "stdio"]
        cmd += ["-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel", str(image)]
        r = subprocess.run(cmd, cwd=d, capture_output=True, text=True, timeout=timeout_s)
        if r.returncode != 0:
            raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, f"the M7 model image failed: {r.stdout.strip()} {r.stderr}")
        angles = np.fromfile(d / "angles.f32", "<f4")
    loop = re.search(r"known loop: (\d+)", r.stdout)
    steps = re.search(r"mean (\d+), min (\d+), max (\d+)", r.stdout)
    if loop is None or steps is None:
        raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, f"the M7 model image printed no counts: {r.stdout.strip()}")
    mean, least, most = (int(x) for x in steps.groups())
    return M7Run(angles.reshape(len(frames), -1), mean, least, most, int(loop.group(1)))
