"""`telefmg calibrate`: glove-free calibration for a new user, guided at the terminal (about 60 s).

The person rests (the band's baseline is captured; the firmware refuses it if the arm moves), then
follows ten prompted poses; the prompted poses are the labels (model_export.calibrate). Writes the
adapted checkpoint and its ONNX pair, the calibration recorded in the metadata; use them with
`telefmg infer | teleop | view | demo --model OUT.step.onnx`. `--from FILE.h5` fits a recording of
the same timeline made elsewhere instead (`telefmg view` records it while it shows the prompts).
Measured on the emulator's unseen users it cuts the error by 13.5 % over the next 12 minutes and by
0.3 % after a quarter of an hour, when the band has drifted (docs/RESULTS.md, "A new user in a minute").
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

from telefmg.cli.args import SPREAD
from telefmg.driver.info import RELAXED_MAX_SPREAD
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import Flag

__all__ = ["register", "checkpoint_for"]

BAND_ON_MIN_COUNTS = 15.0  # the fist must move some sensor's mean this far from the rest (counts)
# A followed calibration fits the prompted poses to 11-14 deg on the emulator (pop100..109, pop200..205); far above, the
# frames did not follow the prompts (late, skipped, another pose) and the adapted model would be worse.
MAX_PROMPT_FIT_DEG = 16.0


def register(sub) -> None:
    p = sub.add_parser(
        "calibrate",
        help="glove-free calibration for a new user: about 60 s of prompted poses adapt a model",
        description=__doc__,
    )
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--port", help="the band: serial device, pyserial URL, or sim://")
    source.add_argument(
        "--from",
        dest="recording",
        metavar="FILE.h5",
        help="a recording of the prompts' timeline from its rest on (its first session), instead of --port",
    )
    p.add_argument(
        "--model",
        default=None,
        help="a checkpoint (.pt), or an ONNX model beside its .pt; the shipped model if left out",
    )
    p.add_argument("--out", required=True, help="OUT.pt, OUT.window.onnx, OUT.step.onnx and OUT.json are written")
    p.add_argument(
        "--max-spread",
        type=SPREAD,
        default=RELAXED_MAX_SPREAD,
        help="baseline refused if a channel moves more (counts)",
    )
    p.set_defaults(func=cmd_calibrate)


def checkpoint_for(model: str | None) -> Path:
    """The checkpoint to adapt: a .pt as given; for an ONNX model, the .pt beside it or, for the
    shipped ONNX, the shipped checkpoint."""
    from ..registry import shipped_checkpoint

    if model is None:
        return shipped_checkpoint()
    p = Path(model)
    if p.suffix == ".pt":
        return p
    if p.suffix == ".onnx":
        stem = p.name.removesuffix(".onnx").removesuffix(".step").removesuffix(".window")
        for cand in (p.with_name(stem + ".pt"), shipped_checkpoint() if stem == "tcn_demo" else None):
            if cand is not None and cand.exists():
                return cand
    raise TeleFMGError(
        ErrorCode.BAD_ARGUMENT,
        f"cannot adapt {model}: give the checkpoint (.pt) it was exported from (`telefmg train` writes one)",
    )


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def _run_prompts(band, rate: float, max_spread: int):
    """Prompts the person through the timeline; returns (calibrated frames, device times s, rest start s)."""
    from telefmg.hand.poses import PROMPT_BASELINE_S, PROMPT_HOLD_S, prompt_steps

    parts = []
    t0 = time.monotonic()
    (rest_text, _, rest_end), *prompts = prompt_steps()
    _say(f"{rest_text} ({rest_end:.0f} s; capturing the baseline)")
    try:
        band.capture_baseline(int(PROMPT_BASELINE_S * rate), max_spread)
    except TeleFMGError as e:
        if e.code == ErrorCode.BASELINE_REFUSED:
            raise TeleFMGError(
                ErrorCode.BASELINE_REFUSED,
                f"the arm moved during the rest prompt ({e.message}); rest the forearm still on your lap, "
                "hand loose, and run `telefmg calibrate` again",
            ) from None
        raise
    parts.append(band.read_available())
    live = sys.stderr.isatty()  # a countdown on one line at a terminal; one line per prompt in a log
    for text, start, end in prompts:
        _wait_until(band, parts, t0 + start)
        _say(f"{text} ({PROMPT_HOLD_S:g} s)")
        while live and (left := t0 + end - time.monotonic()) > 0.05:
            print(f"\r    next in {left:3.0f} s ", end="", file=sys.stderr, flush=True)
            _wait_until(band, parts, min(t0 + end, time.monotonic() + 1.0))
        if live:
            print("\r" + " " * 20 + "\r", end="", file=sys.stderr, flush=True)
    _wait_until(band, parts, t0 + prompts[-1][2])
    parts.append(band.read_available())
    frames = [p for p in parts if len(p)]
    if not frames:
        raise TeleFMGError(ErrorCode.TIMEOUT, "no band frames arrived during the prompts; check the connection")
    flags = np.concatenate([p.flags for p in frames])
    ids = np.concatenate([p.baseline_id for p in frames])
    t_dev = np.concatenate([p.t_device_us for p in frames]) / 1e6
    rest_start = float(t_dev[0]) - 1.0 / rate  # the first frame came one period after the rest began
    keep = ((flags & Flag.BASELINE_APPLIED) != 0) & (ids == band.baseline.id)  # frames on this baseline
    x = np.concatenate([p.calibrated for p in frames]).astype(np.float32)
    return x[keep], t_dev[keep], rest_start


def _wait_until(band, parts: list, deadline: float) -> None:
    while (left := deadline - time.monotonic()) > 0:
        time.sleep(min(left, 0.2))
        parts.append(band.read_available())


def prompts_from_recording(path: str, rate: float, cells: int):
    """(calibrated frames, device times s, rest start s) of a recording that began at the rest prompt."""
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    with open_recording(path) as f:
        names = list_sessions(f)
        if not names:
            raise TeleFMGError(ErrorCode.BAD_FILE, f"{path} holds no session")
        s = load_session(f, names[0])
    if abs(s["rate_hz"] - rate) > 0.5:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"{path} was recorded at {s['rate_hz']:g} Hz, the model runs at {rate:g} Hz: "
            "record the prompts at the model's rate",
        )
    x, t_dev = np.asarray(s["calibrated"], np.float32), np.asarray(s["t_device_us"], np.float64) / 1e6
    if x.ndim != 2 or x.shape[1] != cells or len(x) == 0:
        raise TeleFMGError(
            ErrorCode.MODEL_MISMATCH, f"{path} holds {x.shape} band frames, the model needs {cells} cells"
        )
    ids = np.asarray(s["baseline_id"])
    # on the baseline captured in the rest (the last one): frames before it were on an older one, or raw
    keep = ((np.asarray(s["flags"]) & Flag.BASELINE_APPLIED) != 0) & (ids == ids[-1])
    if not keep.any():
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"{path} has no frame on a baseline: capture one during the rest prompt"
        )
    return x[keep], t_dev[keep], float(t_dev[0]) - 1.0 / rate


def _check_band_on(x: np.ndarray, t_rel: np.ndarray) -> None:
    from telefmg.hand.poses import PROMPT_REST_S, prompt_windows

    windows = {name: (a, b) for name, a, b in prompt_windows()}
    fist = next(v for k, v in windows.items() if k.startswith("fist"))
    rest = (PROMPT_REST_S - 2.5, PROMPT_REST_S - 0.2)  # after the baseline was captured
    in_fist = (t_rel >= fist[0]) & (t_rel <= fist[1])
    in_rest = (t_rel >= rest[0]) & (t_rel <= rest[1])
    if in_fist.sum() < 5:
        raise TeleFMGError(ErrorCode.TIMEOUT, "too few band frames during the prompts; check the connection")
    change = np.abs(x[in_fist].mean(0) - (x[in_rest].mean(0) if in_rest.any() else 0.0)).max()
    if change < BAND_ON_MIN_COUNTS:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"the band barely changed between rest and fist (largest sensor change {change:.0f} counts, "
            f"at least {BAND_ON_MIN_COUNTS:.0f} expected): is it on the forearm, snug, and were the prompts followed?",
        )


def _prompts_from_band(port: str, source: Path, cfg, rate: float, max_spread: int):
    from telefmg.driver import open as open_device

    with open_device(port) as band:
        if band.info.kind != "band":
            raise TeleFMGError(ErrorCode.DEVICE_KIND, f"{port} is a {band.info.kind}, not the FMG band")
        if tuple(band.info.grid_shape) != (cfg.grid_rows, cfg.grid_cols):
            raise TeleFMGError(
                ErrorCode.MODEL_MISMATCH,
                f"{source} is for a {cfg.grid_rows}x{cfg.grid_cols} grid, the band has {band.info.grid_shape}",
            )
        band.start(int(rate))
        return _run_prompts(band, rate, max_spread)


def cmd_calibrate(args) -> int:
    from ..calibrate import CALIBRATION, calibrate_model, calibration_session
    from ..data import data_hash
    from ..trained import TrainedModel

    source = checkpoint_for(args.model)
    model = TrainedModel.load(source)
    cfg, rate = model.config, model.rate_hz
    if args.recording:
        x, t_dev, rest_start = prompts_from_recording(args.recording, rate, cfg.grid_rows * cfg.grid_cols)
    else:
        from telefmg.selftest.store import warn_if_failed

        warn_if_failed(args.port)
        x, t_dev, rest_start = _prompts_from_band(args.port, source, cfg, rate, args.max_spread)
    grid = x.reshape(len(x), cfg.grid_rows, cfg.grid_cols)
    _check_band_on(x, t_dev - rest_start)
    session = calibration_session(grid, t_dev, rest_start, rate_hz=rate)
    before = float(model.errors([session]).mean())
    _say(f"adapting {source.name} to the {len(session)} prompted frames ...")
    adapted = calibrate_model(model, session)
    after = float(adapted.errors([session]).mean())
    if after > MAX_PROMPT_FIT_DEG:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"the band's frames did not follow the prompts: adapted to them, the model still misses the prompted "
            f"poses by {after:.1f} deg (a followed calibration: under {MAX_PROMPT_FIT_DEG:.0f}); nothing was "
            "written: run `telefmg calibrate` again and make each pose when it is shown",
        )
    record = {
        "kind": "glove-free prompts",
        "source": str(source),
        "frames": len(session),
        "settings": CALIBRATION,
        "prompt_fit_deg": {"before": round(before, 2), "after": round(after, 2)},
        "date": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    adapted.calibration = record
    adapted.meta.setdefault("data_hash", data_hash([session]))
    adapted.save(out.with_suffix(".pt"))
    paths = adapted.export(out.parent, out.name)
    summary = {
        "checkpoint": str(out.with_suffix(".pt")),
        **{k: str(v) for k, v in paths.items()},
        "calibration": record,
    }
    out.with_suffix(".json").write_text(json.dumps(summary, indent=1))
    use = paths.get("step", paths["window"])
    _say(f"prompted poses fit: {before:.1f} deg before, {after:.1f} deg after; use --model {use}")
    _say("calibrate again after about 15 minutes on, or after re-donning: the band drifts (docs/RESULTS.md)")
    print(json.dumps(summary))
    return 0
