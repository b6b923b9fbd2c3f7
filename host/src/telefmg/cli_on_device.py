"""`telefmg upload-model`, and `telefmg infer --on-device`: the band's own model, no onnxruntime on the host."""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from .errors import ErrorCode, TeleFMGError
from .protocol import NakCode

__all__ = [
    "register",
    "run_on_device",
    "start_on_device",
    "stream_on_device",
    "drop_waiting_angles",
    "WARMUP_FRAMES",
]


def register(sub) -> None:
    p = sub.add_parser(
        "upload-model", help="send a model blob (telefmg export --on-device) to the band, which then runs it"
    )
    p.add_argument(
        "--port", required=True, help="the band: a device path, any pyserial URL, or sim:// for the emulator"
    )
    p.add_argument("--model", required=True, help="MODEL.fmgm from `telefmg export --on-device`")
    p.set_defaults(func=cmd_upload_model)


def read_blob(path: str) -> bytes:
    from .protocol.model_blob import BlobError, parse_blob

    f = Path(path)
    if not f.is_file():
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{f}: no such file (make one with telefmg export --on-device)")
    data = f.read_bytes()
    try:
        parse_blob(data)  # refused here, with the reason, before anything is sent
    except BlobError as e:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{f}: {e}") from None
    return data


def cmd_upload_model(args) -> int:
    from .device import open as open_device

    blob = read_blob(args.model)
    with open_device(args.port) as band:
        t0 = time.monotonic()
        last = {"shown": -1}

        def progress(done: int, total: int) -> None:
            percent = 100 * done // total
            if sys.stderr.isatty() and percent // 10 != last["shown"]:
                last["shown"] = percent // 10
                print(f"\ruploading: {percent} %", end="", file=sys.stderr, flush=True)

        model_id = band.upload_model(blob, progress)
        seconds = time.monotonic() - t0
        if sys.stderr.isatty():
            print(file=sys.stderr)
        print(json.dumps({"model_id": f"{model_id:08x}", "bytes": len(blob), "seconds": round(seconds, 2)}))
    return 0


def start_on_device(band, rate: int | None, data: bool = False) -> int:
    """ANGLES (and DATA with data=True), at the model's rate: asked of the band when not given (its NAK
    names the rate)."""
    if not band.info.model_id:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            "the band has no model of its own: telefmg upload-model --port PORT --model MODEL.fmgm "
            "(from telefmg export --on-device), or run without --on-device",
        )
    if band.rate_hz:  # the output changes only while stopped (the page's start while streaming)
        band.stop()
    band.set_output(data=data, angles=True)
    try:
        return band.start(rate or band.info.rate_default)
    except TeleFMGError as e:
        nak = getattr(e, "nak", None)
        if rate or nak is None or nak["code"] != NakCode.MODEL_MISMATCH or nak["detail"] >> 24 != 2:
            raise
        return band.start(nak["detail"] & 0xFFFFFF)  # the model's own rate


WARMUP_FRAMES = 60  # the paper's window: the band's first outputs of a stream rest on zero history


def run_on_device(band, args, on_frame, on_idle=None) -> int:
    """Starts the band's ANGLES (a baseline first with --baseline-frames) and streams them into
    on_frame(frames, i) for --duration or --count; returns frames."""
    start_on_device(band, args.rate)
    if args.baseline_frames:
        print(f"relax your arm: baseline over {args.baseline_frames} frames", file=sys.stderr)
        band.capture_baseline(args.baseline_frames, args.max_spread)
        drop_waiting_angles(band)
    return stream_on_device(band, on_frame, on_idle, args.duration, getattr(args, "count", None))


def drop_waiting_angles(band) -> int:
    """Drops the ANGLES that came in meanwhile (during a baseline: computed before it, and old by now),
    so the first one handed on is fresh; resets the loss count to the stream from here."""
    dropped = len(band.read_angles(10**9, timeout=0))
    band.angle_stream.lost = 0
    return dropped


def stream_on_device(band, on_frame, on_idle=None, duration: float | None = None, count: int | None = None) -> int:
    """The band's ANGLES as they come, one at a time (no batching delay: each goes on when it arrives),
    into on_frame(frames, i); on_idle() when a second passes with none. Returns frames."""
    end = None if duration is None else time.monotonic() + duration
    shown = 0
    while (end is None or time.monotonic() < end) and (count is None or shown < count):
        batch = band.read_angles(1, timeout=1.0 if end is None else max(0.0, min(1.0, end - time.monotonic())))
        if len(batch) == 0 and on_idle is not None:
            on_idle()
        for i in range(len(batch)):
            on_frame(batch, i)
            shown += 1
    return shown
