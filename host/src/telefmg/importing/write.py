"""Imported sessions written as a recording (format v2, docs/RECORDING.md "Imported sessions"): the
band stream as a recorder writes it (the sensors in the grid's row-major order), the labels under
their own names and units, where each came from, and what the import found."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.recording.writer import FORMAT, IMPORT_FORMAT_VERSION, checked_path, h5py_module, inline_text

from .assemble import Finding, ImportedSession

__all__ = ["write_imported", "BASELINE_APPLIED"]

BASELINE_APPLIED = 0x04  # the DATA flag a recorded frame carries once a baseline is subtracted


def _dataset(g: object, name: str, data: np.ndarray) -> None:
    chunks = (min(len(data), 1024),) + data.shape[1:] if len(data) else None
    g.create_dataset(name, data=data, fletcher32=True, chunks=chunks)  # type: ignore[attr-defined]


def write_imported(
    path: str | Path, sessions: list[ImportedSession], findings: list[Finding], force: bool = False, preset: str = ""
) -> Path:
    h5py = h5py_module()
    path = checked_path(path)
    if path.exists() and not force:
        raise TeleFMGError(ErrorCode.FILE_EXISTS, f"{path} exists; give another --out or --force to overwrite")
    if not sessions:
        raise TeleFMGError(
            ErrorCode.BAD_FILE, "no usable sessions to write: " + "; ".join(f.message for f in findings[-3:])
        )
    with h5py.File(path, "w", libver="latest") as f:
        f.attrs.update({"format": inline_text(FORMAT), "format_version": IMPORT_FORMAT_VERSION})
        for i, s in enumerate(sessions):
            g = f.create_group(f"session_{i:03d}")
            mine = [x.message for x in findings if x.file in s.source.split(", ")]
            band_info = {
                "imported": True,
                "preset": preset,
                "source": s.source,
                "rows": [int(s.rows[0]), int(s.rows[-1])],
                "grid": list(s.grid),
                "n": int(s.raw.shape[1]),
                "sensor_names": s.sensor_names,
                "dead_cells": [s.sensor_names.index(d) for d in s.dead],
            }
            g.attrs.update(
                {
                    "user": inline_text(json.dumps({"name": s.user})),
                    "band_info": inline_text(json.dumps(band_info)),
                    "glove_info": inline_text("{}"),
                    "rate_hz": float(s.rate_hz),
                    "started": 0.0,
                    "joint_names": inline_text(json.dumps(s.label_names)),
                    "label_units": inline_text(json.dumps(s.label_units)),
                    "glove_calibration": inline_text(""),
                    "notes": inline_text("\n".join([s.name, *s.notes, *mine])),
                }
            )
            n = len(s.raw)
            flags = np.full(n, BASELINE_APPLIED if s.baseline is not None else 0, np.uint8)
            band = g.create_group("band")
            for name, data in (
                ("seq", np.arange(n, dtype=np.int64)),
                ("t_device_us", np.round(s.t_s * 1e6).astype(np.int64)),
                ("t_host", s.t_s.astype(np.float64)),
                ("flags", flags),
                ("baseline_id", np.full(n, 1 if s.baseline is not None else 0, np.uint16)),
                ("raw", s.raw.astype(np.float32)),
                ("calibrated", s.calibrated.astype(np.float32)),
                ("file_row", s.rows.astype(np.int64)),
            ):
                _dataset(band, name, data)
            _dataset(g.create_group("labels"), "values", s.labels.astype(np.float32))
            b = g.create_group("baselines")
            k = 0 if s.baseline is None else 1
            _dataset(b, "id", np.ones(k, np.uint16))
            base = np.zeros((k, n and s.raw.shape[1]), np.float32) if s.baseline is None else s.baseline[None]
            _dataset(b, "mean", base.astype(np.float32))
            _dataset(b, "spread", np.zeros_like(base, np.float32))
            _dataset(b, "t_host", np.zeros(k))
            _dataset(g.create_group("events"), "gaps", np.zeros((0, 2)))
    return path
