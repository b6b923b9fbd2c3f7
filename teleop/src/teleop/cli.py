"""`telefmg teleop | demo | table3`, registered into the telefmg CLI through an entry point."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from telefmg.cli.args import SEED, OldSpelling, number, whole
from telefmg.cli.infer import add_model_args, band_for
from telefmg.driver import Band, Device
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.inference.session import adaptation_reporter

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser(
        "teleop",
        help="drive a robot hand: mujoco, udp://HOST:PORT, lsl, or a ROS 1 / ROS 2 driver",
        description="Band -> streaming model -> retargeting -> safety rules -> a robot hand sink.",
    )
    add_model_args(p)
    p.add_argument("--hand", default="allegro", help="allegro, five, or a hand JSON file")
    p.add_argument(
        "--sink",
        action="append",
        default=None,
        help="where the commands go (give it again for several): mujoco (default), udp://HOST:PORT (JSON, "
        "docs/TELEOP.md), lsl, ros1:///allegroHand_0/joint_cmd (master from ROS_MASTER_URI), "
        "ros1://HOST:PORT/TOPIC, or ros2://allegroHand/joint_cmd (sensor_msgs/JointState; docs/TELEOP.md)",
    )
    p.add_argument(
        "--ros-home-on-exit", action="store_true", help="ROS 1: send 'home' on the driver's lib_cmd when teleop ends"
    )
    p.add_argument("--smooth", action="store_true", help="One-Euro filter on the predicted angles")
    p.add_argument(
        "--snap",
        action="store_true",
        help="gesture-aware output: a held pose near one of the paper's gestures and grasps is sent as that pose "
        "(teleop/pose_snap.py; off by default: on Table III's validation seeds it holds fewer tasks, docs/RESULTS.md)",
    )
    p.add_argument(
        "--stale-ms",
        type=number(above=0, hi=10000, what="milliseconds"),
        default=150.0,
        help="no frame for this long: hold, then ease open",
    )
    p.add_argument(
        "--max-velocity",
        type=number(above=0, hi=100, what="rad/s"),
        default=8.0,
        help="joint speed limit, rad/s",
    )
    p.add_argument("--gif", default=None, help="mujoco sink: write a GIF of the run")
    p.set_defaults(func=cmd_teleop)

    p = sub.add_parser(
        "demo",
        help="one-command demo on the emulator: band, baseline, model, Allegro hand doing "
        "the paper's gestures and grasps; GIF, PNG strip, summary",
    )
    p.add_argument(
        "--out",
        default="telefmg-demo",
        help="directory for demo.gif, strip.png, angles.png, summary.*",
    )
    p.add_argument("--hand", default="allegro", help="allegro (grasps scored by physics) or five (by pose)")
    p.add_argument("--seed", type=SEED, default=3, help="the virtual user's session seed")
    p.add_argument("--user", default="train", help="virtual user: train, user1 .. user4")
    p.add_argument("--model", default=None, help="ONNX model, with --on-device a .fmgm blob (default: the shipped TCN)")
    p.add_argument(
        "--on-device",
        action="store_true",
        help="the band runs the model itself (the blob in its flash) and streams ANGLES; no model on the host",
    )
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser(
        "table3",
        help="task success in simulation (paper's Table III): gestures and grasps, "
        "5 users, before and after fine-tuning; takes minutes",
    )
    p.add_argument(
        "--model",
        "--checkpoint",
        action=OldSpelling,
        old=("--checkpoint",),
        default=None,
        help="the base model, a .pt from `telefmg train` (default: the shipped tcn_demo.pt)",
    )
    p.add_argument(
        "--attempts",
        type=whole(1, 1000, "an attempt count"),
        default=20,
        help="attempts per task and user",
    )
    p.add_argument(
        "--users",
        default="train,user1,user2,user3,user4",
        help="virtual users, comma-separated; every one but train is also fine-tuned for",
    )
    p.add_argument(
        "--finetune-minutes",
        type=number(above=0, hi=600, what="minutes"),
        default=5.0,
        help="minutes each new user records to fine-tune on, 60 %% protocol, 40 %% tasks",
    )
    p.add_argument("--epochs", type=whole(0, 1000, "an epoch count"), default=8, help="fine-tuning epochs")
    p.add_argument(
        "--lr",
        type=number(above=0, hi=1, what="a learning rate"),
        default=1e-4,
        help="fine-tuning learning rate",
    )
    p.add_argument("--seed", type=SEED, default=7, help="seeds the users' sessions and the fine-tuning")
    p.add_argument(
        "--seeds",
        default=None,
        help="comma-separated evaluation seeds: the whole table once per seed, each figure the mean over them "
        "with its spread (make table3 uses 5); overrides --seed",
    )
    p.add_argument(
        "--jobs", type=whole(1, 64, "a worker count"), default=2, help="with --seeds: seeds run side by side"
    )
    p.add_argument(
        "--snap",
        action="store_true",
        help="each user's before column also through the pose snapper (teleop --snap)",
    )
    p.add_argument(
        "--new-user-model",
        default=None,
        help="a multi-user model, .pt (`make new-users` writes build/new-users/multi_user.pt): adds each new "
        "user's zero-shot, calibrated and fine-tuned columns",
    )
    p.add_argument(
        "--on-device",
        action="store_true",
        help="beside each model, the band's own: its int8 blob run by the firmware core on the same frames; "
        "writes TABLE3_ON_DEVICE.md and table3_on_device.json (the host's table stays as it is)",
    )
    p.add_argument("--out", required=True, help="directory for TABLE3.md and table3.json")
    p.add_argument(
        "--results",
        default=None,
        help="merge the figures into this JSON (e.g. bench/results.json): with --seeds the table3_* means "
        "(teleop/table3_seeds.py), with --on-device the host against the band; a single seed writes none",
    )
    p.set_defaults(func=cmd_table3)


def cmd_teleop(args) -> int:
    from .pipeline import Pipeline
    from .pose_snap import PoseSnapper
    from .retarget import load_hand
    from .safety import SafetyConfig
    from .sinks import make_sinks
    from .smoothing import OneEuro

    hand = load_hand(args.hand)
    sink = make_sinks(args.sink or ["mujoco"], hand, ros_home_on_exit=args.ros_home_on_exit)
    safety = SafetyConfig(stale_s=args.stale_ms / 1000, max_velocity_rad_s=args.max_velocity)
    smoothing = OneEuro() if args.smooth else None
    snapper = PoseSnapper() if args.snap else None
    band: Device
    if args.on_device:  # the band's own ANGLES through the same safety, smoothing and sinks
        from telefmg.driver import open_band

        band = open_band(args.port, low_latency=True)
        pipe = Pipeline(band, None, hand, sink, safety, smoothing, snapper=snapper)
    else:
        band, runner = band_for(args)
        pipe = Pipeline(band, runner, hand, sink, safety, smoothing, snapper=snapper)
    try:
        if args.on_device:
            if args.baseline_frames:
                print(f"relax your arm: baseline over {args.baseline_frames} frames", file=sys.stderr)
            pipe.run_on_device(
                rate=args.rate, baseline_frames=args.baseline_frames, max_spread=args.max_spread, duration=args.duration
            )
        else:
            pipe.run(args.duration, on_frame=adaptation_reporter(runner))  # "adapting: 42 s of 60" on stderr
    except KeyboardInterrupt:
        pass
    finally:
        band.close()
        pipe.wind_down()  # hold, then ease open: the last commands every sink gets
        if args.gif and hasattr(sink, "write_gif"):
            print(sink.write_gif(args.gif))
        sink.close()
    summary: dict[str, object] = {"latency": pipe.log.latency_stats(), "commands": len(pipe.log.commands)}
    if args.on_device and isinstance(band, Band):
        summary |= {"on_device": True, "frames_lost": band.angle_stream.lost}
    print(json.dumps(summary), file=sys.stderr)
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo

    summary = run_demo(
        args.out, hand=args.hand, seed=args.seed, user=args.user, model=args.model, on_device=args.on_device
    )
    print(json.dumps(summary, indent=1))
    return 0


def cmd_table3(args) -> int:
    from .table3 import markdown_table3, run_table3_for_model

    if args.attempts < 1 or args.finetune_minutes <= 0:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "--attempts must be >= 1 and --finetune-minutes > 0")
    if args.seeds:
        return _table3_seeds(args)
    res = run_table3_for_model(
        args.model,
        tuple(args.users.split(",")),
        args.attempts,
        args.finetune_minutes,
        args.epochs,
        args.lr,
        args.seed,
        args.new_user_model,
        args.on_device,
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    res["model"] = (  # no machine's path in the file
        Path(args.model).name
        if args.model
        else "tcn_demo.pt, the shipped plain TCN (it holds more tasks than the shipped donning-adapted tcn_film: "
        "docs/RESULTS.md, the shipped models on the tasks)"
    )
    name = "table3_on_device" if args.on_device else "table3"
    (out / f"{name}.json").write_text(json.dumps(res, indent=1) + "\n")
    md = markdown_table3(res)
    (out / f"{name.upper()}.md").write_text(md)
    if args.results and args.on_device:
        from .table3_figures import merge_on_device_figures

        merge_on_device_figures(args.results, res)
    print(md)
    return 0


def _table3_seeds(args) -> int:
    from dataclasses import asdict

    from .pose_snap import SnapConfig
    from .table3 import markdown_table3
    from .table3_seeds import SeedRun, markdown_seeds, run_table3_seeds, seed_figures

    try:
        seeds = [int(x) for x in args.seeds.split(",") if x.strip()]
    except ValueError:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"--seeds {args.seeds!r}: give whole numbers, e.g. 7,17,27"
        ) from None
    if not seeds or len(set(seeds)) != len(seeds) or args.new_user_model or args.on_device:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            "--seeds needs distinct seeds and runs the base columns only (without --new-user-model and --on-device)",
        )
    run = SeedRun(
        args.model,
        tuple(args.users.split(",")),
        args.attempts,
        args.finetune_minutes,
        args.epochs,
        args.lr,
        snap=asdict(SnapConfig()) if args.snap else None,
    )
    res = run_table3_seeds(run, seeds, args.jobs)
    res["model"] = Path(args.model).name if args.model else "tcn_demo.pt, the shipped plain TCN"
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table3.json").write_text(json.dumps(res, indent=1) + "\n")
    first = res["seeds"][str(seeds[0])]
    first["model"] = res["model"]
    md = markdown_seeds(res) + f"\nSeed {seeds[0]} alone:\n\n" + markdown_table3(first)
    (out / "TABLE3.md").write_text(md)
    if args.results:
        from telefmg.figures import merge_figures

        merge_figures(args.results, seed_figures(res["summary"]))
    print(md)
    return 0
