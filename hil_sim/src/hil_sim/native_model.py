"""ctypes binding to the firmware core's TCN step (firmware/core/tcn_step.cpp, built by `make native`):
the same code the band runs on its model blob, here on the host."""

from __future__ import annotations

import ctypes

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol.model_blob import BLOB_ERRORS, BlobError, parse_blob

from .native import _load

__all__ = ["NativeModel", "BLOB_ERRORS"]


class NativeModel:
    """A blob loaded by the firmware core; `run(frames)` steps it over (T, rows, cols) counts. `widen`:
    give it the arena a band with room gives (an int8 blob's matrices widened to int16 at bind)."""

    def __init__(self, blob: bytes, widen: bool = False) -> None:
        self._lib = _load()
        err = ctypes.c_int(0)
        buf = (ctypes.c_uint8 * len(blob)).from_buffer_copy(blob)
        self._h = self._lib.tf_model_open(buf, len(blob), int(widen), ctypes.byref(err))
        if not self._h:
            if err.value == 100:
                raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, "out of memory loading the model blob")
            reason = BLOB_ERRORS[err.value] if err.value < len(BLOB_ERRORS) else str(err.value)
            raise BlobError(f"the firmware core refused the blob: {reason}")
        self.shape, _ = parse_blob(blob)

    @property
    def model_id(self) -> int:
        return int(self._lib.tf_model_id(self._h))

    @property
    def arena_floats(self) -> int:
        return int(self._lib.tf_model_arena_floats(self._h))

    @property
    def fast_arena_floats(self) -> int:
        return int(self._lib.tf_model_fast_arena_floats(self._h))

    @property
    def widened(self) -> bool:
        return bool(self._lib.tf_model_widened(self._h))

    def reset(self) -> None:
        self._lib.tf_model_reset(self._h)

    def run(self, frames: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(frames, dtype=np.float32).reshape(len(frames), self.shape.inputs)
        out = np.empty((len(x), self.shape.outputs), np.float32)
        fp = ctypes.POINTER(ctypes.c_float)
        self._lib.tf_model_run(self._h, x.ctypes.data_as(fp), len(x), out.ctypes.data_as(fp))
        return out

    def close(self) -> None:
        if self._h:
            self._lib.tf_model_close(self._h)
            self._h = None

    def __del__(self) -> None:
        self.close()
