"""Reading recordings (schema in docs/RECORDING.md) without trusting them: a finished file is opened
without SWMR (SWMR only to follow a file being written, or one whose writer was killed), a file cut
short is refused by comparing its size with the end the superblock records, and every group,
dataset and attribute a reader uses is checked, so nothing is invented for what is missing."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .writer import FORMAT, FORMAT_VERSION, attr_text, checked_path, h5py_module

__all__ = ["open_recording", "list_sessions", "load_session", "load_stream", "session_summary"]

HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
STREAM_FIELDS = {"seq": 1, "t_device_us": 1, "t_host": 1, "flags": 1, "baseline_id": 1, "raw": 2, "calibrated": 2}


def _bad(path: str | Path, why: str) -> TeleFMGError:
    return TeleFMGError(ErrorCode.BAD_FILE, f"{path}: {why}")


@contextlib.contextmanager
def _damage_reported(f: Any) -> Any:
    """What HDF5 raises on a damaged file (bad checksums, broken heaps) as a clear error naming it."""
    try:
        yield
    except (OSError, KeyError, ValueError, RuntimeError, TypeError) as e:
        raise _bad(
            f.filename,
            f"damaged ({str(e).splitlines()[0] if str(e) else type(e).__name__}); "
            "the parts that read before this are not used",
        ) from None


def _stored_eof(path: Path) -> int | None:
    """End of file the superblock records (superblock versions 2 and 3, what h5py writes with
    libver='latest'), or None where the layout is older."""
    with path.open("rb") as f:
        head = f.read(48)
    if not head.startswith(HDF5_SIGNATURE) or len(head) < 36 or head[8] not in (2, 3) or head[9] != 8:
        return None
    return int.from_bytes(head[28:36], "little")


def open_recording(path: str | Path, follow: bool = False) -> Any:
    """Open a recording read-only (follow=True: one that is still being written)."""
    h5py = h5py_module()
    path = checked_path(path)
    if not path.is_file():
        raise _bad(path, "no such file" if not path.exists() else "not a file")
    if not h5py.is_hdf5(path):
        raise _bad(path, "not an HDF5 file; `telefmg record` writes recordings")
    size, eof = path.stat().st_size, _stored_eof(path)
    if eof is not None and size < eof:
        raise _bad(
            path, f"truncated: {size} of its {eof} bytes are there (cut off while copying?); nothing in it is read"
        )
    try:
        f = h5py.File(path, "r", swmr=follow)
    except OSError as e:
        if follow or not any(w in str(e) for w in ("already open", "lock", "consistency")):
            raise _bad(path, f"cannot be read as HDF5: {str(e).splitlines()[0]}") from None
        try:  # a writer still has it (or was killed): read what it flushed, as SWMR readers do
            f = h5py.File(path, "r", swmr=True)
        except OSError as e2:
            raise _bad(path, f"cannot be read as HDF5: {str(e2).splitlines()[0]}") from None
    try:
        with _damage_reported(f):
            _check_format(f, path)
    except BaseException:
        f.close()
        raise
    return f


def _check_format(f: Any, path: Path) -> None:
    if attr_text(f.attrs.get("format")) != FORMAT:
        raise _bad(path, f"HDF5 but not a TeleFMG recording (no format={FORMAT!r})")
    try:
        version = int(f.attrs.get("format_version"))
    except (TypeError, ValueError):
        raise _bad(path, f"format_version {f.attrs.get('format_version')!r} is not a number") from None
    if version > FORMAT_VERSION:
        raise _bad(
            path,
            f"uses recording format v{version}; this telefmg reads up to v{FORMAT_VERSION}: pip install -U telefmg",
        )


def list_sessions(f: Any) -> list[str]:
    with _damage_reported(f):
        names = sorted(k for k in f if k.startswith("session_"))
        for name in names:
            if not isinstance(f[name], h5py_module().Group):
                raise _bad(f.filename, f"{name} is a dataset, not a session group")
    return names


def _json_attr(g: Any, name: str, default: str) -> Any:
    text = attr_text(g.attrs.get(name, default))
    try:
        return json.loads(text if text is not None else "not text")
    except (TypeError, ValueError):
        raise _bad(g.file.filename, f"{g.name} attribute {name} is not JSON") from None


def _stream(g: Any, stream: str) -> dict[str, np.ndarray]:
    """The stream's datasets, checked for presence, shape and numeric type, all of one length."""
    h5py, where = h5py_module(), f"{g.name}/{stream}"
    if stream not in g or not isinstance(g[stream], h5py.Group):
        raise _bad(g.file.filename, f"{where} is missing")
    out = {}
    for name, ndim in STREAM_FIELDS.items():
        ds = g[stream].get(name)
        if not isinstance(ds, h5py.Dataset) or ds.ndim != ndim or ds.dtype.kind not in "iuf":
            raise _bad(g.file.filename, f"{where}/{name} is missing or not a {ndim}-D numeric dataset")
        out[name] = ds[()]
    lengths = {k: len(v) for k, v in out.items()}
    if len(set(lengths.values())) > 1:
        raise _bad(g.file.filename, f"{where} datasets differ in length: {lengths}")
    return out


def load_stream(f: Any, name: str, stream: str) -> dict[str, np.ndarray] | None:
    """One stream of a session (band or glove: seq, t_device_us, t_host, flags, baseline_id, raw,
    calibrated), checked as load_session checks the band's; None when the session has no such stream."""
    with _damage_reported(f):
        return _stream(f[name], stream) if stream in f[name] else None


def load_session(f: Any, name: str) -> dict[str, Any]:
    """Arrays of one session: band raw/calibrated/t_host/t_device_us/seq/flags/baseline_id, labels
    (N, 10) where present (an imported session: values (N, K), label_names, label_units, grid), metadata."""
    with _damage_reported(f):
        return _load_session(f, name)


_BAND_KEYS = ("raw", "calibrated", "t_host", "t_device_us", "seq", "flags", "baseline_id")  # what load_session returns


def _load_session(f: Any, name: str) -> dict[str, Any]:
    g = f[name]
    out = {"name": name, "user": _json_attr(g, "user", "{}"), "band_info": _json_attr(g, "band_info", "{}")}
    try:
        out["rate_hz"] = float(g.attrs["rate_hz"])
    except (KeyError, TypeError, ValueError):
        raise _bad(f.filename, f"{name} has no numeric rate_hz") from None
    band = _stream(g, "band")
    out.update({k: band[k] for k in _BAND_KEYS})
    if "labels" in g and "values" in g["labels"]:
        _imported_labels(f, g, out)
    elif "labels" in g:
        lab = g["labels"].get("angles")
        if lab is None or lab.ndim != 2 or lab.shape[1] != 10:
            raise _bad(f.filename, f"{name}/labels/angles is missing or not (N, 10)")
        n = min(len(lab), len(out["raw"]))
        for k in _BAND_KEYS:
            out[k] = out[k][:n]
        out["angles"] = lab[:n]
        if "true_angles" in g["labels"]:
            out["true_angles"] = g["labels/true_angles"][:n]
    return out


def _imported_labels(f: Any, g: Any, out: dict[str, Any]) -> None:
    """An imported session's labels (N, K) under their names and units, and its grid (v2)."""
    lab, name = g["labels/values"], g.name
    names, units = _json_attr(g, "joint_names", "[]"), _json_attr(g, "label_units", "[]")
    if not isinstance(lab, h5py_module().Dataset) or lab.ndim != 2 or lab.dtype.kind != "f":
        raise _bad(f.filename, f"{name}/labels/values is not a 2-D float dataset")
    if not (isinstance(names, list) and isinstance(units, list) and len(names) == len(units) == lab.shape[1]):
        raise _bad(f.filename, f"{name}: joint_names and label_units do not name the {lab.shape[1]} labels")
    grid = out["band_info"].get("grid")
    width = out["raw"].shape[1]
    if not (isinstance(grid, list) and len(grid) == 2 and all(isinstance(v, int) and v > 0 for v in grid)):
        raise _bad(f.filename, f"{name}: band_info has no grid [rows, cols]")
    if grid[0] * grid[1] != width:
        raise _bad(f.filename, f"{name}: its {grid[0]}x{grid[1]} grid is not the band's {width} channels")
    n = min(len(lab), len(out["raw"]))
    for k in _BAND_KEYS:
        out[k] = out[k][:n]
    out.update(values=lab[:n], label_names=[str(v) for v in names], label_units=[str(v) for v in units])
    out["grid"] = (int(grid[0]), int(grid[1]))


def session_summary(f: Any, name: str) -> dict[str, Any]:
    """What `telefmg inspect` prints for one session."""
    with _damage_reported(f):
        return _session_summary(f, name)


def _session_summary(f: Any, name: str) -> dict[str, Any]:
    g = f[name]
    band = _stream(g, "band")  # every frame, even past the labels' end
    session = _load_session(f, name)
    t, n = band["t_host"], len(band["t_host"])
    base = g.get("baselines/id")
    if base is None:
        raise _bad(f.filename, f"{name}/baselines is missing")
    s = {
        "name": name,
        "user": _json_attr(g, "user", "{}"),
        "band_frames": n,
        "duration_s": float(t[-1] - t[0]) if n > 1 else 0.0,
        "rate_hz": session["rate_hz"],
        "baseline_ids": base[()].tolist(),
        "gaps": len(g["events/gaps"]) if "events/gaps" in g else 0,
    }
    if n > 1:
        seq = band["seq"]
        s["sequence_span"] = int(seq[-1] - seq[0] + 1)
        s["missing_frames"] = int(seq[-1] - seq[0] + 1 - n)
    if "values" in session:  # imported
        s["labelled_frames"] = int(np.isfinite(session["values"]).all(1).sum())
        s["labels"] = dict(zip(session["label_names"], session["label_units"]))
        s["grid"] = list(session["grid"])
        s["imported_from"] = session["band_info"].get("source", "")
    elif "labels" in g:
        lab = session["angles"]
        s["labelled_frames"] = int(np.isfinite(lab).all(1).sum())
        s["glove_frames"] = len(_stream(g, "glove")["seq"])
    return s
