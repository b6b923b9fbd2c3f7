"""ctypes binding to the firmware core built for the host (firmware/ports/native, `make native`)."""

from __future__ import annotations

import ctypes
import os
from importlib import resources
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import BAND_CHANNELS, GLOVE_CHANNELS, MAX_CHANNELS, DeviceKind

from .board_shape import BoardShape

__all__ = ["NativeDevice", "library_path", "BAND", "GLOVE"]

BAND, GLOVE = DeviceKind.BAND, DeviceKind.GLOVE  # what tf_sim_create takes
STORAGE_MAX = 1024  # bytes: over the largest baseline image (firmware/core/baseline.hpp)
_lib = None


def library_path() -> Path:
    """The core built for this PC: $TELEFMG_SIM_LIB, else the copy `make native` puts in this package."""
    if "TELEFMG_SIM_LIB" in os.environ:
        return Path(os.environ["TELEFMG_SIM_LIB"])
    return Path(str(resources.files("hil_sim") / "_native" / "libtelefmg_sim.so"))


def _load() -> ctypes.CDLL:
    global _lib
    if _lib is not None:
        return _lib
    path = library_path()
    if not path.exists():
        raise TeleFMGError(
            ErrorCode.SIM_UNAVAILABLE,
            f"emulator core not built: {path} is missing; run `make native` in the repository",
        )
    lib = ctypes.CDLL(str(path))
    vp, u8p = ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint8)
    dp, fp = ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_float)
    sigs = {
        "tf_sim_create": ([ctypes.c_int], vp),
        "tf_sim_create_band": ([ctypes.c_uint8] * 4 + [u8p] + [ctypes.c_uint16] * 3, vp),
        "tf_sim_destroy": ([vp], None),
        "tf_sim_begin": ([vp], None),
        "tf_sim_use_flash_model": ([vp, u8p, ctypes.c_size_t], ctypes.c_uint32),
        "tf_sim_load_storage": ([vp, u8p, ctypes.c_size_t], ctypes.c_int),
        "tf_sim_storage": ([vp, u8p, ctypes.c_size_t], ctypes.c_size_t),
        "tf_sim_set_link": ([vp, ctypes.c_int, ctypes.c_uint32], None),
        "tf_sim_set_tx_capacity": ([vp, ctypes.c_size_t], None),
        "tf_sim_set_conversion_ns": ([vp, ctypes.c_uint32], None),
        "tf_sim_set_sensors": ([vp, vp, vp, ctypes.c_size_t], None),  # addresses: a cast a scan costs more
        "tf_sim_set_stuck_bank": ([vp, ctypes.c_int], None),
        "tf_sim_set_read_noise": ([vp, dp, ctypes.c_size_t, ctypes.c_uint64], None),
        "tf_sim_rx": ([vp, u8p, ctypes.c_size_t], None),
        "tf_sim_advance_ns": ([vp, ctypes.c_uint64], ctypes.c_uint32),
        "tf_sim_next_tick_ns": ([vp], ctypes.c_uint64),
        "tf_sim_take_tx": ([vp, u8p, ctypes.c_size_t], ctypes.c_size_t),
        "tf_sim_tx_pending": ([vp], ctypes.c_size_t),
        "tf_sim_now_ns": ([vp], ctypes.c_uint64),
        "tf_sim_period_us": ([vp], ctypes.c_uint32),
        "tf_sim_streaming": ([vp], ctypes.c_int),
        "tf_sim_stats": ([vp, ctypes.POINTER(ctypes.c_uint32)], None),
        "tf_sim_last_raw": ([vp, ctypes.POINTER(ctypes.c_uint16)], None),
        # the TCN step on its own (native_model.py)
        "tf_model_open": ([u8p, ctypes.c_size_t, ctypes.c_int, ctypes.POINTER(ctypes.c_int)], vp),
        "tf_model_close": ([vp], None),
        "tf_model_reset": ([vp], None),
        "tf_model_run": ([vp, fp, ctypes.c_size_t, fp], None),
        "tf_model_id": ([vp], ctypes.c_uint32),
        "tf_model_arena_floats": ([vp], ctypes.c_size_t),
        "tf_model_fast_arena_floats": ([vp], ctypes.c_size_t),
        "tf_model_widened": ([vp], ctypes.c_int),
    }
    for name, (args, res) in sigs.items():
        fn = getattr(lib, name)
        fn.argtypes, fn.restype = args, res
    _lib = lib
    return lib


STAT_NAMES = (
    "frames_scanned",
    "frames_sent",
    "frames_dropped",
    "scan_overruns",
    "rx_frames",
    "rx_crc_errors",
    "rx_framing_errors",
    "rx_rejected",
)


class NativeDevice:
    """One band or glove: the firmware core with simulated ADC, clock, link queue and EEPROM."""

    def __init__(self, kind: int, storage: bytes | None = None, board: BoardShape | None = None) -> None:
        """board: a band of another shape (a replayed recording's device); None: the band's or glove's own."""
        self._lib = _load()
        self.kind = kind
        self.n_channels = board.n if board is not None else BAND_CHANNELS if kind == BAND else GLOVE_CHANNELS
        if board is None:
            self._h = self._lib.tf_sim_create(int(kind))
        else:
            places = np.ascontiguousarray(board.places, dtype=np.uint8)
            self._h = self._lib.tf_sim_create_band(
                board.n,
                board.n_banks,
                board.rows,
                board.cols,
                places.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)),
                board.rate_min,
                board.rate_max,
                board.rate_default,
            )
        if not self._h:
            raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, "could not create the simulated device (or its board)")
        if storage:
            buf = (ctypes.c_uint8 * len(storage)).from_buffer_copy(storage)
            self._lib.tf_sim_load_storage(self._h, buf, len(storage))
        self._lib.tf_sim_begin(self._h)
        self._tx = (ctypes.c_uint8 * 65536)()
        self._stats = (ctypes.c_uint32 * 8)()

    def close(self) -> None:
        if self._h:
            self._lib.tf_sim_destroy(self._h)
            self._h = None

    def __del__(self) -> None:
        self.close()

    def use_flash_model(self, blob: bytes) -> int:
        """The band's model in flash (as `make teensy MODEL=` builds it); 0, or code << 24 | detail."""
        buf = (ctypes.c_uint8 * len(blob)).from_buffer_copy(blob)
        return int(self._lib.tf_sim_use_flash_model(self._h, buf, len(blob)))

    def set_link(self, kind: int, bytes_per_s: int) -> None:
        self._lib.tf_sim_set_link(self._h, kind, bytes_per_s)

    def set_tx_capacity(self, n: int) -> None:
        self._lib.tf_sim_set_tx_capacity(self._h, n)

    def set_sensors(self, volts: np.ndarray, tau_us: np.ndarray) -> None:
        v = np.ascontiguousarray(volts, dtype=np.float64)
        t = np.ascontiguousarray(tau_us, dtype=np.float64)
        self._lib.tf_sim_set_sensors(self._h, v.ctypes.data, t.ctypes.data, len(v))  # v, t live through it

    def set_circuit_faults(self, stuck_bank: int | None, read_noise_v: np.ndarray, seed: int) -> None:
        """hw= faults of the circuit (hardware.py): a stuck bank MOSFET, per-sample noise by channel."""
        self._lib.tf_sim_set_stuck_bank(self._h, -1 if stuck_bank is None else int(stuck_bank))
        noise = np.ascontiguousarray(read_noise_v, dtype=np.float64)
        self._lib.tf_sim_set_read_noise(
            self._h, noise.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), len(noise), seed & (2**64 - 1)
        )

    def rx(self, data: bytes) -> None:
        if data:
            buf = (ctypes.c_uint8 * len(data)).from_buffer_copy(data)
            self._lib.tf_sim_rx(self._h, buf, len(data))

    def advance_ns(self, ns: int) -> int:
        """Runs the device for ns of virtual time; returns the timer wake-ups served."""
        return int(self._lib.tf_sim_advance_ns(self._h, max(int(ns), 0)))

    @property
    def now_ns(self) -> int:
        return int(self._lib.tf_sim_now_ns(self._h))

    @property
    def next_tick_ns(self) -> int:
        return int(self._lib.tf_sim_next_tick_ns(self._h))

    def take_tx(self, cap: int = 65536) -> bytes:
        n = self._lib.tf_sim_take_tx(self._h, self._tx, min(cap, 65536))
        return ctypes.string_at(self._tx, n)

    def tx_pending(self) -> int:
        return int(self._lib.tf_sim_tx_pending(self._h))

    @property
    def period_us(self) -> int:
        return int(self._lib.tf_sim_period_us(self._h))

    @property
    def streaming(self) -> bool:
        return bool(self._lib.tf_sim_streaming(self._h))

    def stats(self) -> dict[str, int]:
        self._lib.tf_sim_stats(self._h, self._stats)
        return dict(zip(STAT_NAMES, self._stats))

    def storage(self) -> bytes:
        buf = (ctypes.c_uint8 * STORAGE_MAX)()
        n = self._lib.tf_sim_storage(self._h, buf, STORAGE_MAX)
        return bytes(buf[:n])

    def last_raw(self) -> np.ndarray:
        out = (ctypes.c_uint16 * MAX_CHANNELS)()
        self._lib.tf_sim_last_raw(self._h, out)
        return np.array(out[: self.n_channels], dtype=np.uint16)
