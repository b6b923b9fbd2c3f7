"""ONNX models on the host (onnxruntime only): metadata checks against the device, and runners for
the streaming step model (state kept in bound buffers, swapped each step) and the window model."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .errors import ErrorCode, TeleFMGError
from .protocol.wire import DATA_COMPATIBLE_VERSIONS

__all__ = [
    "load_model",
    "check_against_device",
    "StepRunner",
    "WindowRunner",
    "make_runner",
    "default_model_path",
    "model_file",
    "shipped_models",
    "adaptation_kind",
    "RUNS_AS_PLAIN",
    "CALIBRATABLE",
    "stale_calibration_note",
]

# A glove-free calibration's gain is gone after about this long on the arm: the band drifts
# (creep, warming, sweat; measured on the emulator, docs/RESULTS.md "A new user in a minute").
CALIBRATION_FRESH_MIN = 15.0


ASSETS = Path(__file__).parent / "assets"

# How a model adapts to each donning decides what can run it: these kinds need nothing at run time
# (features aligned in training), so the band runs them too; these can be calibrated without the glove.
RUNS_AS_PLAIN = (None, "coral")
CALIBRATABLE = (None, "donning", "coral")


def adaptation_kind(adaptation: dict | str | None) -> str | None:
    """The kind a model's "adaptation" metadata names ({"kind": ..., "seconds": ...}), None for none."""
    return adaptation.get("kind", "unnamed") if isinstance(adaptation, dict) else adaptation or None


def default_model_path() -> Path:
    return ASSETS / "tcn_demo.step.onnx"


def shipped_models() -> list[str]:
    """The names of the streaming models that come with the driver (`--model NAME`)."""
    return sorted(p.name.removesuffix(".step.onnx") for p in ASSETS.glob("*.step.onnx"))


def model_file(path: str | Path) -> Path:
    """A model's file: the path as given, or a shipped model's name (tcn_demo, tcn_film)."""
    if Path(path).exists():
        return Path(path)
    if str(path) in shipped_models():
        return ASSETS / f"{path}.step.onnx"
    raise TeleFMGError(
        ErrorCode.BAD_FILE,
        f"no such model {path}; give an ONNX file from `telefmg export` or a shipped model: "
        + ", ".join(shipped_models()),
    )


def _session(path: str | Path, threads: int = 1):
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


def load_model(path: str | Path):
    """(session, metadata dict) of a file or a shipped model's name. Refuses ONNX files without
    TeleFMG metadata."""
    path = model_file(path)
    sess = _session(path)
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


def _check_metadata(meta: dict, path) -> None:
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


def check_against_device(meta: dict, info, rate_hz: float | None = None) -> None:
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


class StepRunner:
    """The streaming TCN: one frame in, angles out, O(1) per step."""

    def __init__(self, sess, meta: dict) -> None:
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
        return self._angles_np[0].copy()


class WindowRunner:
    """Any window model: keeps the last H frames and runs the whole window each step."""

    def __init__(self, sess, meta: dict) -> None:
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
        return self.sess.run(None, {"window": self.buf})[0][0]


def _check_input_shape(sess, meta: dict, path) -> None:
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


def stale_calibration_note(meta: dict, now_s: float | None = None) -> str | None:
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


def make_runner(path: str | Path, rate_hz: float | None = None, track_drift: bool = False):
    """The runner for an ONNX model; a model that adapts to each donning comes wrapped in a
    DonningAdapter (FilmAdapter for a conditioned one) reading the stream at rate_hz (default: the
    model's rate), tracking the drift after the minute when asked (drift_tracker.py)."""
    sess, meta = load_model(path)
    _check_input_shape(sess, meta, path)
    runner = (StepRunner if meta["telefmg_model"] == "step" else WindowRunner)(sess, meta)
    kind = adaptation_kind(meta.get("adaptation"))
    if kind in RUNS_AS_PLAIN:
        return runner
    if kind not in ("donning", "film"):
        raise TeleFMGError(
            ErrorCode.BAD_FILE,
            f"{path} adapts by {kind!r}, which needs torch at run time; export a model trained with "
            "`telefmg train --adapt donning` (or film, coral) to run it live",
        )
    from .donning_adapt import DonningAdapter
    from .donning_film import FilmAdapter

    adapter = FilmAdapter if kind == "film" else DonningAdapter
    return adapter(runner, rate_hz or float(meta["sample_rate_hz"]), track_drift)
