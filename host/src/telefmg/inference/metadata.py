"""What an ONNX model says of itself (onnxruntime only): its TeleFMG metadata read and checked, and
checked again against the device it is to be fed by: grid, sensor map, protocol, rate, input shape."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from telefmg.driver.info import DeviceInfo
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol.wire import DATA_COMPATIBLE_VERSIONS

from .assets import model_file

__all__ = [
    "open_session",
    "load_model",
    "check_against_device",
    "check_input_shape",
    "stale_calibration_note",
    "CALIBRATION_FRESH_MIN",
]

# A glove-free calibration's gain is gone after about this long on the arm: the band drifts
# (creep, warming, sweat; measured on the emulator, docs/RESULTS.md "A new user in a minute").
CALIBRATION_FRESH_MIN = 15.0


def open_session(path: str | Path, threads: int = 1) -> Any:
    import onnxruntime as ort

    so = ort.SessionOptions()
    so.intra_op_num_threads = threads
    so.inter_op_num_threads = 1
    so.add_session_config_entry("session.intra_op.allow_spinning", "0")
    try:
        return ort.InferenceSession(str(path), so, providers=["CPUExecutionProvider"])
    except FileNotFoundError:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"no such model {path}; `make model` builds the demo model") from None
    except Exception as e:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{path} is not a usable ONNX model: {str(e).splitlines()[0]}") from None


def load_model(path: str | Path) -> tuple[Any, dict[str, Any]]:
    """(session, metadata dict) of a file or a shipped model's name. Refuses ONNX files without
    TeleFMG metadata."""
    path = model_file(path)
    sess = open_session(path)
    raw = sess.get_modelmeta().custom_metadata_map
    if "telefmg_model" not in raw:
        raise TeleFMGError(
            ErrorCode.MODEL_MISMATCH,
            f"{path} has no TeleFMG metadata (rate, window, sensor order); export it with `telefmg export`",
        )
    meta = {}
    for k, v in raw.items():
        try:
            meta[k] = json.loads(v)
        except json.JSONDecodeError:
            meta[k] = v
    _check_metadata(meta, path)
    return sess, meta


REQUIRED: dict[str, type | tuple[type, ...]] = {
    "grid_rows": int,
    "grid_cols": int,
    "window": int,
    "sample_rate_hz": (int, float),
    "sensor_order": list,
    "protocol_version": int,
}


def _check_metadata(meta: dict[str, Any], path: str | Path) -> None:
    kind = meta.get("telefmg_model")
    bad = [] if kind in ("step", "window") else [f"telefmg_model={kind!r} (step or window)"]
    need = dict(REQUIRED)
    if kind == "step":
        need.update(state_inputs=list, state_outputs=list)
    bad += [
        f"{k} ({'missing' if k not in meta else 'wrong type'})"
        for k, t in need.items()
        if not isinstance(meta.get(k), t) or isinstance(meta.get(k), bool)
    ]
    if not bad:
        order = meta["sensor_order"]
        if not all(isinstance(o, dict) and {"row", "col"} <= set(o) for o in order):
            bad.append("sensor_order (needs row and col of each channel)")
    if bad:
        raise TeleFMGError(
            ErrorCode.MODEL_MISMATCH,
            f"{path}: TeleFMG metadata is incomplete: {', '.join(bad)}; export the model with `telefmg export`",
        )


def check_against_device(meta: dict[str, Any], info: DeviceInfo, rate_hz: float | None = None) -> None:
    """Refuse a model that would be fed the wrong frames: grid, sensor map, protocol, rate."""
    problems = []
    if (meta["grid_rows"], meta["grid_cols"]) != tuple(info.grid_shape):
        problems.append(
            f"grid {meta['grid_rows']}x{meta['grid_cols']} vs device {info.grid_shape[0]}x{info.grid_shape[1]}"
        )
    dev_order = [(s.row, s.col) for s in info.sensors]
    model_order = [(s["row"], s["col"]) for s in meta["sensor_order"]]
    if dev_order != model_order:
        problems.append("sensor order differs from the device's sensor map")
    if (
        meta.get("protocol_version") not in DATA_COMPATIBLE_VERSIONS
        or info.protocol_version not in DATA_COMPATIBLE_VERSIONS
    ):
        problems.append(f"protocol v{meta.get('protocol_version')} vs device v{info.protocol_version}")
    if rate_hz is not None and abs(float(meta["sample_rate_hz"]) - rate_hz) > 1e-6:
        problems.append(f"trained at {meta['sample_rate_hz']:g} Hz, streaming at {rate_hz:g} Hz")
    if problems:
        raise TeleFMGError(
            ErrorCode.MODEL_MISMATCH,
            "model does not fit this device: "
            + "; ".join(problems)
            + " (retrain or re-export for this band, or stream at the model's rate)",
        )


def check_input_shape(sess: Any, meta: dict[str, Any], path: str | Path) -> None:
    """The graph's frame input must be the grid its metadata names (a hand-edited or foreign model
    may say 4x7 and take 3x3); otherwise it would fail on the first frame, inside the reader."""
    grid = [int(meta["grid_rows"]), int(meta["grid_cols"])]
    inp = sess.get_inputs()[0]
    want = [1, *grid] if meta["telefmg_model"] == "step" else [1, int(meta["window"]), *grid]
    got = [d if isinstance(d, int) else None for d in inp.shape]
    if len(got) != len(want) or any(g is not None and g != w for g, w in zip(got, want)):
        raise TeleFMGError(
            ErrorCode.MODEL_MISMATCH,
            f"{path}: input {inp.name!r} has shape {inp.shape}, but its "
            f"metadata (and the device) need {want}: re-export the model with `telefmg export`",
        )


def stale_calibration_note(meta: dict[str, Any], now_s: float | None = None) -> str | None:
    """What to tell the person when the model's glove-free calibration (`telefmg calibrate`) is
    older than CALIBRATION_FRESH_MIN; None for a fresh one, an uncalibrated model or no readable date."""
    import time

    cal = meta.get("calibration")
    if not isinstance(cal, dict) or not isinstance(cal.get("date"), str):
        return None
    try:
        made = time.mktime(time.strptime(cal["date"], "%Y-%m-%dT%H:%M:%S"))
    except (ValueError, OverflowError):
        return None
    age_min = ((time.time() if now_s is None else now_s) - made) / 60.0
    if age_min < CALIBRATION_FRESH_MIN:
        return None
    return (
        f"note: this model was calibrated {age_min:.0f} min ago ({cal['date']}); a calibration lasts about "
        f"{CALIBRATION_FRESH_MIN:.0f} minutes on the arm, as the band drifts: run `telefmg calibrate` again"
    )
