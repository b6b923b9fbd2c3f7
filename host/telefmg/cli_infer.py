"""`telefmg infer | teleop | demo`."""
from __future__ import annotations

import json
import sys

from .errors import ErrorCode, TeleFMGError

__all__ = ["register"]


def _model_args(p) -> None:
    from .inference import default_model_path
    p.add_argument("--port", required=True, help="serial device, any pyserial URL, or sim:// for the emulator")
    p.add_argument("--model", default=str(default_model_path()), help="ONNX step or window model (default: shipped demo)")
    p.add_argument("--rate", type=float, default=None, help="Hz (default: the model's rate)")
    p.add_argument("--baseline-frames", type=int, default=60, help="capture a baseline first (0: use the stored one)")
    p.add_argument("--max-spread", type=int, default=150, help="baseline refused if a channel moves more (counts)")
    p.add_argument("--duration", type=float, default=None, help="seconds (default: until Ctrl-C)")


def register(sub) -> None:
    p = sub.add_parser("infer", help="streaming inference: joint angles as a table or JSON lines")
    _model_args(p)
    p.add_argument("--format", default="table", choices=["table", "jsonl"])
    p.add_argument("--count", type=int, default=None, help="stop after this many frames")
    p.set_defaults(func=cmd_infer)

    p = sub.add_parser("teleop", help="drive a robot hand: mujoco, udp://HOST:PORT or lsl")
    _model_args(p)
    p.add_argument("--hand", default="allegro", help="allegro, five, or a hand JSON file")
    p.add_argument("--sink", default="mujoco", help="mujoco (default), udp://HOST:PORT (JSON, docs/TELEOP.md) or lsl")
    p.add_argument("--smooth", action="store_true", help="One-Euro filter on the predicted angles")
    p.add_argument("--stale-ms", type=float, default=150.0, help="no frame for this long: hold, then ease open")
    p.add_argument("--max-velocity", type=float, default=8.0, help="rad/s")
    p.add_argument("--gif", default=None, help="mujoco sink: write a GIF of the run")
    p.set_defaults(func=cmd_teleop)

    p = sub.add_parser("demo", help="one-command demo on the emulator: band, baseline, model, Allegro hand doing "
                       "the paper's gestures and grasps; GIF, PNG strip, summary")
    p.add_argument("--out", default="telefmg-demo", help="directory for demo.gif, strip.png, angles.png, summary.*")
    p.add_argument("--hand", default="allegro", help="allegro (grasps scored by physics) or five (by pose)")
    p.add_argument("--seed", type=int, default=3, help="the virtual user's session seed")
    p.add_argument("--user", default="train", help="virtual user: train, user1 .. user4")
    p.add_argument("--model", default=None, help="ONNX model (default: the shipped TCN)")
    p.set_defaults(func=cmd_demo)


def _start(args):
    from .device import open as open_device
    from .inference import check_against_device, make_runner
    runner = make_runner(args.model)
    rate = args.rate or runner.meta["sample_rate_hz"]
    band = open_device(args.port, low_latency=True)
    try:
        check_against_device(runner.meta, band.info, rate)
        band.start(int(rate))
        if args.baseline_frames:
            print(f"relax your arm: baseline over {args.baseline_frames} frames", file=sys.stderr)
            band.capture_baseline(args.baseline_frames, args.max_spread)
        elif not band.baseline_valid:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "the band has no baseline; drop --baseline-frames 0")
    except BaseException:
        band.close()
        raise
    return band, runner


def cmd_infer(args) -> int:
    from .joints import JOINT_NAMES
    from .teleop import Pipeline
    band, runner = _start(args)
    fmt = args.format

    def show(part, i, angles):
        if fmt == "jsonl":
            print(json.dumps({"seq": int(part.seq[i]), "t_host": float(part.t_host[i]),
                              **{n: round(float(a), 2) for n, a in zip(JOINT_NAMES, angles)}}))
        else:
            print(f"{int(part.seq[i]):8d} " + " ".join(f"{a:6.1f}" for a in angles))
    try:
        if fmt == "table":
            print("     seq " + " ".join(f"{n[:6]:>6}" for n in JOINT_NAMES))
        log = Pipeline(band, runner).run(args.duration, args.count, on_frame=show)
    except KeyboardInterrupt:
        log = None
    finally:
        band.close()
    if log is not None:
        print(json.dumps({"latency": log.latency_stats()}), file=sys.stderr)
    return 0


def cmd_teleop(args) -> int:
    from .retarget import load_hand
    from .safety import OneEuro, SafetyConfig
    from .sinks import make_sink
    from .teleop import Pipeline
    hand = load_hand(args.hand)
    sink = make_sink(args.sink, hand)
    band, runner = _start(args)
    pipe = Pipeline(band, runner, hand, sink, SafetyConfig(stale_s=args.stale_ms / 1000, max_velocity_rad_s=args.max_velocity),
                    OneEuro() if args.smooth else None)
    try:
        pipe.run(args.duration)
    except KeyboardInterrupt:
        pass
    finally:
        band.close()
        if args.gif and hasattr(sink, "write_gif"):
            print(sink.write_gif(args.gif))
        sink.close()
    print(json.dumps({"latency": pipe.log.latency_stats(), "commands": len(pipe.log.commands)}), file=sys.stderr)
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo
    summary = run_demo(args.out, hand=args.hand, seed=args.seed, user=args.user, model=args.model)
    print(json.dumps(summary, indent=1))
    return 0
