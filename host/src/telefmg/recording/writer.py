"""HDF5 recordings (schema in docs/RECORDING.md): a writer that flushes every second and survives
kill -9 (HDF5 SWMR). Reading: recording_reader.py."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, cast

import numpy as np

from telefmg.driver.frames import Frames
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.hand.joints import JOINT_NAMES

__all__ = [
    "RecordingWriter",
    "FORMAT",
    "FORMAT_VERSION",
    "RECORDED_FORMAT_VERSION",
    "IMPORT_FORMAT_VERSION",
    "h5py_module",
    "checked_path",
    "inline_text",
    "attr_text",
]

# v1: the band's and glove's sessions; v2 adds imported sessions (any grid, labels with names and
# units: docs/RECORDING.md). A recorder still writes v1, so older readers keep reading its files.
FORMAT, FORMAT_VERSION = "telefmg-recording", 2
RECORDED_FORMAT_VERSION, IMPORT_FORMAT_VERSION = 1, 2
_STREAM_FIELDS = {
    "seq": np.int64,
    "t_device_us": np.int64,
    "t_host": np.float64,
    "flags": np.uint8,
    "baseline_id": np.uint16,
}


def checked_path(path: str | Path) -> Path:
    """The path, refused with a clear error when a part of it is longer than file systems allow."""
    p = Path(path)
    for part in p.parts:
        if len(os.fsencode(part)) > 255:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"file name too long ({len(os.fsencode(part))} bytes; at most 255): {part[:40]}...",
            )
    return p


def inline_text(text: str) -> np.bytes_:
    """Text attributes as fixed-length UTF-8, stored inside the checksummed object header: h5py's
    default variable-length strings live in the global heap, whose damage can hang libhdf5 on read
    (found by `make fuzz`)."""
    return cast(np.bytes_, np.bytes_(text.encode("utf-8")))


def attr_text(value: object) -> str | None:
    """A text attribute as str, whether written inline (bytes) or by older writers (str)."""
    if isinstance(value, (bytes, np.bytes_)):
        return bytes(value).decode("utf-8", errors="replace")
    return value if isinstance(value, str) else None


def h5py_module() -> Any:
    try:
        import h5py
    except ImportError:
        raise TeleFMGError(ErrorCode.MISSING_EXTRA, "recordings need h5py: pip install 'telefmg[record]'") from None
    return h5py


# Every dataset carries a Fletcher-32 checksum per chunk: a damaged chunk is refused on read, not
# returned as numbers.
class RecordingWriter:
    """One session of one recording file. Datasets are created up front, then SWMR is switched on so
    every flush leaves a file that opens, even after the recorder is killed."""

    def __init__(
        self,
        path: str | Path,
        *,
        append: bool = False,
        force: bool = False,
        user: dict[str, Any] | None = None,
        band_info: dict[str, Any] | None = None,
        glove_info: dict[str, Any] | None = None,
        rate_hz: float = 0,
        glove_calibration: str = "",
        flush_s: float = 1.0,
        notes: str = "",
        with_true_angles: bool = False,
    ) -> None:
        h5py = h5py_module()
        path = checked_path(path)
        if path.exists() and not (append or force):
            raise TeleFMGError(
                ErrorCode.FILE_EXISTS, f"{path} exists; use --append to add a session or --force to overwrite"
            )
        mode = "a" if append and path.exists() else "w"
        try:
            self.f = h5py.File(path, mode, libver="latest")
        except OSError as e:
            raise TeleFMGError(ErrorCode.BAD_FILE, f"cannot write {path}: {e}") from None
        if mode == "a" and attr_text(self.f.attrs.get("format")) != FORMAT:
            self.f.close()
            raise TeleFMGError(ErrorCode.BAD_FILE, f"{path} is not a TeleFMG recording; refusing to append")
        had = self.f.attrs.get("format_version", 0) if mode == "a" else 0
        version = max(RECORDED_FORMAT_VERSION, int(had) if isinstance(had, (int, np.integer)) else 0)
        self.f.attrs.update({"format": inline_text(FORMAT), "format_version": version})
        idx = len([k for k in self.f if k.startswith("session_")])
        g = self.f.create_group(f"session_{idx:03d}")
        g.attrs.update(
            {
                "user": inline_text(json.dumps(user or {})),
                "band_info": inline_text(json.dumps(band_info or {})),
                "glove_info": inline_text(json.dumps(glove_info or {})),
                "rate_hz": rate_hz,
                "started": time.time(),
                "joint_names": inline_text(json.dumps(list(JOINT_NAMES))),
                "glove_calibration": inline_text(glove_calibration),
                "notes": inline_text(notes),
            }
        )
        self.group = g
        self.datasets = {}
        n_band = (band_info or {}).get("n", 28)
        self._make("band", n_band)
        if glove_info is not None:
            self._make("glove", 10)
            self.datasets["glove/angles"] = g["glove"].create_dataset(
                "angles", (0, 10), np.float32, fletcher32=True, maxshape=(None, 10), chunks=(256, 10)
            )
            lab = g.create_group("labels")
            self.datasets["labels/angles"] = lab.create_dataset(
                "angles", (0, 10), np.float32, fletcher32=True, maxshape=(None, 10), chunks=(256, 10)
            )
            if with_true_angles:  # emulator sessions also keep the virtual hand's exact angles
                self.datasets["labels/true_angles"] = lab.create_dataset(
                    "true_angles", (0, 10), np.float32, fletcher32=True, maxshape=(None, 10), chunks=(256, 10)
                )
        b = g.create_group("baselines")
        for name, shape, dt in (
            ("id", (0,), np.uint16),
            ("mean", (0, n_band), np.float32),
            ("spread", (0, n_band), np.float32),
            ("t_host", (0,), np.float64),
        ):
            self.datasets[f"baselines/{name}"] = b.create_dataset(
                name, shape, dt, fletcher32=True, maxshape=(None,) + shape[1:]
            )
        ev = g.create_group("events")
        self.datasets["events/gaps"] = ev.create_dataset(
            "gaps", (0, 2), np.float64, fletcher32=True, maxshape=(None, 2)
        )
        self.f.swmr_mode = True
        self._flush_s, self._last_flush = flush_s, time.monotonic()
        self.counts = {"band": 0, "glove": 0, "labels": 0}

    def _make(self, stream: str, n: int) -> None:
        s = self.group.create_group(stream)
        for name, dt in _STREAM_FIELDS.items():
            self.datasets[f"{stream}/{name}"] = s.create_dataset(
                name, (0,), dt, fletcher32=True, maxshape=(None,), chunks=(1024,)
            )
        self.datasets[f"{stream}/raw"] = s.create_dataset(
            "raw", (0, n), np.uint16, fletcher32=True, maxshape=(None, n), chunks=(256, n)
        )
        self.datasets[f"{stream}/calibrated"] = s.create_dataset(
            "calibrated", (0, n), np.float32, fletcher32=True, maxshape=(None, n), chunks=(256, n)
        )

    def _append(self, key: str, values: np.ndarray) -> None:
        ds = self.datasets[key]
        n = len(values)
        if n == 0:
            return
        ds.resize(ds.shape[0] + n, axis=0)
        ds[-n:] = values

    def write_frames(self, stream: str, f: Frames, angles: np.ndarray | None = None) -> None:
        for name in _STREAM_FIELDS:
            self._append(f"{stream}/{name}", getattr(f, name))
        self._append(f"{stream}/raw", f.raw)
        self._append(f"{stream}/calibrated", f.calibrated)
        if angles is not None:
            self._append(f"{stream}/angles", angles)
        self.counts[stream] += len(f)
        self.maybe_flush()

    def write_labels(self, angles: np.ndarray, true_angles: np.ndarray | None = None) -> None:
        self._append("labels/angles", angles.astype(np.float32))
        if true_angles is not None:
            self._append("labels/true_angles", true_angles.astype(np.float32))
        self.counts["labels"] += len(angles)
        self.maybe_flush()

    def write_baseline(self, bid: int, mean: np.ndarray, spread: np.ndarray) -> None:
        self._append("baselines/id", np.array([bid], np.uint16))
        self._append("baselines/mean", mean[None].astype(np.float32))
        self._append("baselines/spread", spread[None].astype(np.float32))
        self._append("baselines/t_host", np.array([time.time()]))

    def write_gap(self, t0: float, t1: float) -> None:
        self._append("events/gaps", np.array([[t0, t1]]))

    def maybe_flush(self) -> None:
        if time.monotonic() - self._last_flush >= self._flush_s:
            self.flush()

    def flush(self) -> None:
        self.f.flush()
        self._last_flush = time.monotonic()

    def close(self) -> None:
        try:
            self.flush()
        finally:
            self.f.close()

    def __enter__(self) -> RecordingWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
