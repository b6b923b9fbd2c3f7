"""`telefmg infer`: streaming inference on a band; its option set and start-up are shared with teleop."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

    from telefmg.driver import AngleFrames, Device, Frames
    from telefmg.inference.runners import Runner
import argparse
import json
import sys

from telefmg.driver.info import RELAXED_FRAMES, RELAXED_MAX_SPREAD
from telefmg.errors import ErrorCode, TeleFMGError

from .args import BASELINE_FRAMES, COUNT, RATE_HZ, SECONDS, SPREAD

__all__ = ["register", "add_model_args", "band_for", "parse_dead_cells"]


def add_model_args(p: argparse.ArgumentParser) -> None:
    from telefmg.inference import default_model_path

    p.add_argument("--port", required=True, help="serial device, any pyserial URL, or sim:// for the emulator")
    p.add_argument(
        "--model",
        default=str(default_model_path()),
        help="ONNX step or window model, or a shipped one by name: tcn_demo (the default), tcn_film (adapts to each "
        "donning from its first minute)",
    )
    p.add_argument("--rate", type=RATE_HZ, default=None, help="Hz (default: the model's rate)")
    p.add_argument(
        "--baseline-frames",
        type=BASELINE_FRAMES,
        default=RELAXED_FRAMES,
        help="capture a baseline first (0: use the stored one)",
    )
    p.add_argument(
        "--max-spread",
        type=SPREAD,
        default=RELAXED_MAX_SPREAD,
        help="baseline refused if a channel moves more (counts)",
    )
    p.add_argument("--duration", type=SECONDS, default=None, help="seconds (default: until Ctrl-C)")
    p.add_argument(
        "--dead-cells",
        default="",
        help="channels the model treats as dead (they read their baseline), e.g. 3,17; 'selftest': the cells "
        "the last `telefmg selftest` of this port distrusted",
    )
    p.add_argument(
        "--on-device",
        action="store_true",
        help="the band's own model (telefmg upload-model): ANGLES from the band, --model unused, no onnxruntime",
    )


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("infer", help="streaming inference: joint angles as a table or JSON lines")
    add_model_args(p)
    p.add_argument(
        "--track-drift",
        action="store_true",
        help="for a model that adapts to each donning: after the first minute, re-estimate its statistics "
        "while the wearer moves as in that minute (off by default: on the emulator it did not help, "
        "docs/RESULTS.md)",
    )
    p.add_argument("--format", default="table", choices=["table", "jsonl"], help="output format")
    p.add_argument("--count", type=COUNT, default=None, help="stop after this many frames (default: until Ctrl-C)")
    p.set_defaults(func=cmd_infer)


def band_for(args: argparse.Namespace) -> tuple[Device, Runner]:
    """(band, runner) for the options add_model_args gave (telefmg.inference.session.start_band)."""
    from telefmg.inference.session import start_band

    return start_band(
        args.port,
        args.model,
        rate=args.rate,
        baseline_frames=args.baseline_frames,
        max_spread=args.max_spread,
        track_drift=getattr(args, "track_drift", False),
        dead_cells=parse_dead_cells(args.dead_cells, args.port) if args.dead_cells else (),
    )


def cmd_infer_on_device(args: argparse.Namespace) -> int:
    from telefmg.driver import open_band
    from telefmg.hand.joints import JOINT_NAMES

    width = max(len(n) for n in JOINT_NAMES)
    header = f"{'seq':>8}  " + " ".join(f"{n:>{width}}" for n in JOINT_NAMES) + "   (the band's own model)"

    def show(frames: AngleFrames, i: int) -> None:
        nonlocal header
        seq, angles = int(frames.seq[i]), frames.angles[i]
        if header and args.format == "table":
            print(header)
        header = ""
        if args.format == "jsonl":
            row = {"seq": seq, "t_host": float(frames.t_host[i]), "on_device": True}
            print(json.dumps({**row, **{n: round(float(a), 2) for n, a in zip(JOINT_NAMES, angles)}}))
        else:
            print(f"{seq:8d}  " + " ".join(f"{a:{width}.1f}" for a in angles))

    with open_band(args.port, low_latency=True) as band:
        if args.baseline_frames:
            print(f"relax your arm: baseline over {args.baseline_frames} frames", file=sys.stderr)
        try:
            band.run_angles(
                show,
                rate=args.rate,
                baseline_frames=args.baseline_frames,
                max_spread=args.max_spread,
                duration=args.duration,
                count=args.count,
            )
        except KeyboardInterrupt:
            pass
        lost = band.angle_stream.lost
    print(json.dumps({"on_device": True, "frames_lost": lost}), file=sys.stderr)
    return 0


def cmd_infer(args: argparse.Namespace) -> int:
    from telefmg.hand.joints import JOINT_NAMES
    from telefmg.inference.live import StreamingInference
    from telefmg.inference.session import adaptation_reporter

    if args.on_device:
        return cmd_infer_on_device(args)

    band, runner = band_for(args)
    fmt = args.format

    # joint names in full (thumb_mcp, thumb_pip, ...) so MCP and PIP columns read apart
    width = max(len(n) for n in JOINT_NAMES)

    from telefmg.inference.dead_cells import unwrapped
    from telefmg.inference.donning import DonningAdapter

    inner = unwrapped(runner)
    adapter = inner if isinstance(inner, DonningAdapter) else None  # a model that adapts to each donning
    say_state = adaptation_reporter(runner)

    def show(part: Frames, i: int, angles: np.ndarray) -> None:
        warming = runner.warming_up  # history not yet full: flagged, not a pose
        say_state()
        if fmt == "jsonl":
            row = {"seq": int(part.seq[i]), "t_host": float(part.t_host[i]), "warming_up": warming}
            if adapter is not None:
                row["adapting"] = adapter.adapting
            print(json.dumps({**row, **{n: round(float(a), 2) for n, a in zip(JOINT_NAMES, angles)}}))
        else:
            mark = "w" if warming else " "
            print(f"{int(part.seq[i]):8d}{mark} " + " ".join(f"{a:{width}.1f}" for a in angles))

    try:
        if fmt == "table":
            print(
                f"{'seq':>8}  "
                + " ".join(f"{n:>{width}}" for n in JOINT_NAMES)
                + f"   (w: warming up, the first {runner.meta['window']} frames)"
            )
        log = StreamingInference(band, runner).run(args.duration, args.count, on_frame=show)
    except KeyboardInterrupt:
        log = None
    finally:
        band.close()
    if log is not None:
        print(json.dumps({"latency": log.latency_stats()}), file=sys.stderr)
    return 0


def parse_dead_cells(text: str, port: str, n: int = 28) -> list[int]:
    """'3,17' -> [3, 17]; 'selftest' -> the cells the last self-test of `port` distrusted."""
    if text.strip() == "selftest":
        from telefmg.selftest.store import last_result  # read only when asked: not at every command's start

        last = last_result(port)
        if last is None:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"--dead-cells selftest: no self-test of {port} yet; run telefmg selftest --port {port}",
            )
        return [int(c) for c in last.get("distrusted_cells", [])]
    try:
        cells = [int(c) for c in text.split(",") if c.strip()]
    except ValueError:
        cells = [-1]
    if any(not 0 <= c < n for c in cells):
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"--dead-cells {text!r}: give channels 0..{n - 1} separated by commas, or 'selftest'",
        )
    return cells
