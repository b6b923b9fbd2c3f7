"""Runners for ONNX models on the host (onnxruntime only): the streaming step model (state kept in
bound buffers, swapped each step) and the window model, and `make_runner`, which picks one for a model
file and wraps a model that adapts to each donning in its live adapter."""

from __future__ import annotations

from pathlib import Path
from typing import Any, cast

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .adaptations import adaptation_of
from .metadata import check_input_shape, load_model
from .runner_api import Runner

__all__ = ["Runner", "StepRunner", "WindowRunner", "make_runner"]


class StepRunner:
    """The streaming TCN: one frame in, angles out, O(1) per step."""

    def __init__(self, sess: Any, meta: dict[str, Any]) -> None:
        import onnxruntime as ort

        self.sess, self.meta = sess, meta
        self.rows, self.cols = meta["grid_rows"], meta["grid_cols"]
        self._frame = np.zeros((1, self.rows, self.cols), np.float32)
        self._in = {i.name: i for i in sess.get_inputs()}
        outs = sess.get_outputs()
        self.state_in, self.state_out = meta["state_inputs"], meta["state_outputs"]
        shapes = [self._in[n].shape for n in self.state_in]
        self._bufs = [[ort.OrtValue.ortvalue_from_numpy(np.zeros(s, np.float32)) for s in shapes] for _ in range(2)]
        # On the CPU an OrtValue made from a numpy array uses that array's memory (no copy), so a
        # step writes the frame into self._frame and reads self._angles_np: no conversions per step.
        self._frame_v = ort.OrtValue.ortvalue_from_numpy(self._frame)
        self._angles_np = np.zeros(outs[0].shape, np.float32)
        self._angles = ort.OrtValue.ortvalue_from_numpy(self._angles_np)
        self._io = [sess.io_binding(), sess.io_binding()]
        for k in range(2):  # binding k reads buffer set k and writes set 1-k; steps alternate
            io = self._io[k]
            io.bind_ortvalue_input("frame", self._frame_v)
            for name, v in zip(self.state_in, self._bufs[k]):
                io.bind_ortvalue_input(name, v)
            io.bind_ortvalue_output(outs[0].name, self._angles)
            for name, v in zip(self.state_out, self._bufs[1 - k]):
                io.bind_ortvalue_output(name, v)
        self._k = 0
        self.steps = 0

    @property
    def warming_up(self) -> bool:
        """True until the model has seen a whole window: its first outputs rest on zero history."""
        return self.steps < int(self.meta["window"])

    def reset(self) -> None:
        self.steps = 0
        for bufs in self._bufs:
            for v in bufs:
                v.update_inplace(np.zeros(v.shape(), np.float32))

    def step(self, frame: np.ndarray) -> np.ndarray:
        self._frame[0] = frame.reshape(self.rows, self.cols)
        self.sess.run_with_iobinding(self._io[self._k])
        self._k = 1 - self._k
        self.steps += 1
        return cast(np.ndarray, self._angles_np[0].copy())


class WindowRunner:
    """Any window model: keeps the last H frames and runs the whole window each step."""

    def __init__(self, sess: Any, meta: dict[str, Any]) -> None:
        self.sess, self.meta = sess, meta
        self.h = int(meta["window"])
        self.buf = np.zeros((1, self.h, meta["grid_rows"], meta["grid_cols"]), np.float32)
        self.filled = 0

    @property
    def warming_up(self) -> bool:
        """True until the window holds real frames only (before that it is padded)."""
        return self.filled < self.h

    def reset(self) -> None:
        self.buf[:] = 0
        self.filled = 0

    def step(self, frame: np.ndarray) -> np.ndarray:
        self.buf[0, :-1] = self.buf[0, 1:]
        self.buf[0, -1] = frame.reshape(self.buf.shape[2:])
        if self.filled == 0:
            self.buf[0, :-1] = self.buf[0, -1]  # before H frames: pad with the first frame
        self.filled += 1
        return cast(np.ndarray, self.sess.run(None, {"window": self.buf})[0][0])


def make_runner(path: str | Path, rate_hz: float | None = None, track_drift: bool = False) -> Runner:
    """The runner for an ONNX model; a model that adapts to each donning comes wrapped in a
    DonningAdapter (FilmAdapter for a conditioned one) reading the stream at rate_hz (default: the
    model's rate), tracking the drift after the minute when asked (drift_tracker.py)."""
    sess, meta = load_model(path)
    check_input_shape(sess, meta, path)
    runner = (StepRunner if meta["telefmg_model"] == "step" else WindowRunner)(sess, meta)
    kind = adaptation_of(meta.get("adaptation"))
    if kind.live == "plain":
        return runner
    if kind.live is None:
        raise TeleFMGError(
            ErrorCode.BAD_FILE,
            f"{path} adapts by {kind.name!r}, which needs torch at run time; export a model trained with "
            "`telefmg train --adapt donning` (or film, coral) to run it live",
        )
    from .donning import DonningAdapter
    from .film import FilmAdapter

    adapter = FilmAdapter if kind.live == "film" else DonningAdapter
    return adapter(runner, rate_hz or float(meta["sample_rate_hz"]), track_drift)
