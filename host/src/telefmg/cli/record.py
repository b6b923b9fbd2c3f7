"""`telefmg record | inspect | glove-calibrate | collect`."""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable
from typing import Any

from telefmg.driver.info import RELAXED_FRAMES, RELAXED_MAX_SPREAD
from telefmg.errors import ErrorCode, TeleFMGError

from .args import BASELINE_FRAMES, RATE_HZ, SECONDS, SPREAD, OldSpelling, number

__all__ = ["register"]

PROTOCOL_PHASES = [
    ("relax", "Relax your arm on the table, hand open and still"),
    ("fingers_1", "Move one finger at a time, slowly, through its whole range"),
    ("fingers_2", "Now move two fingers together"),
    ("fingers_3", "Three fingers together"),
    ("fingers_4", "Four fingers together"),
    ("fingers_5", "All fingers together; also move your wrist and turn your forearm"),
    ("gestures", "Gestures: open hand, close hand, index point, thumbs-up, V-sign"),
    ("grasps", "Grasps: ball, bottle, pole, pinch a card, lift a bag with four fingers"),
]


def _recording_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--port",
        "--band",
        dest="port",
        required=True,
        action=OldSpelling,
        old=("--band",),
        help="the band: a device path, any pyserial URL, or sim://",
    )
    p.add_argument("--glove", default=None, help="glove port; for the emulator: sim://?device=glove")
    p.add_argument("--out", required=True, help="FILE.h5")
    p.add_argument("--rate", type=RATE_HZ, default=40, help="Hz; the file stores the rate the device acknowledged")
    p.add_argument("--user", default="", help="user name stored with the session")
    p.add_argument(
        "--anthropometrics",
        default=None,
        metavar="L,LOWER,UPPER",
        help="forearm length, lower and upper circumference in cm",
    )
    p.add_argument("--glove-calibration", default=None, metavar="FILE", help="from `telefmg glove-calibrate`")
    p.add_argument(
        "--baseline-frames",
        type=BASELINE_FRAMES,
        default=RELAXED_FRAMES,
        help="relaxed frames for the baseline (0: skip)",
    )
    p.add_argument(
        "--max-spread",
        type=SPREAD,
        default=RELAXED_MAX_SPREAD,
        help="baseline refused if a channel moves more (counts)",
    )
    g = p.add_mutually_exclusive_group()
    g.add_argument("--append", action="store_true", help="add a session to an existing recording")
    g.add_argument("--force", action="store_true", help="overwrite an existing file")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("record", help="record a labelled session to HDF5")
    _recording_args(p)
    p.add_argument("--duration", type=SECONDS, required=True, help="seconds")
    p.set_defaults(func=cmd_record)

    p = sub.add_parser("collect", help="guided collection: prompts through the paper's protocol while recording")
    _recording_args(p)
    p.add_argument("--phase-s", type=SECONDS, default=60.0, help="seconds per phase")
    p.set_defaults(func=cmd_collect)

    p = sub.add_parser("inspect", help="summarise a recording")
    p.add_argument("file", help="a recording (HDF5) from record, collect or sim-dataset")
    p.add_argument("--json", action="store_true", help="the summary as JSON")
    p.set_defaults(func=cmd_inspect)

    p = sub.add_parser("glove-calibrate", help="calibrate the glove from reference poses (flat, half, fist)")
    p.add_argument("--port", required=True, help="glove port; emulator: 'sim://?device=glove&scenario=calibration'")
    p.add_argument("--out", required=True, help="calibration JSON to write")
    p.add_argument(
        "--hold-s",
        type=number(1, 60, what="seconds to hold each pose,"),
        default=4.0,
        help="seconds to hold each reference pose",
    )
    p.set_defaults(func=cmd_glove_calibrate)


def _user(args: argparse.Namespace) -> dict[str, Any]:
    user = {"name": args.user}
    if args.anthropometrics:
        try:
            length, lower, upper = (float(x) for x in args.anthropometrics.split(","))
        except ValueError:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT, "--anthropometrics takes three numbers: L,LOWER,UPPER (cm)"
            ) from None
        user.update(forearm_length_cm=length, lower_circumference_cm=lower, upper_circumference_cm=upper)
    return user


def _run_recording(
    args: argparse.Namespace, duration_s: float, on_tick: Callable[[float], None] | None = None
) -> dict[str, Any]:
    from telefmg.driver import open as open_device
    from telefmg.hand.glove import GloveCalibration
    from telefmg.recording.recorder import record_session
    from telefmg.recording.writer import RecordingWriter

    cal = GloveCalibration.load(args.glove_calibration) if args.glove_calibration else None
    band = open_device(args.port)
    glove = None
    try:
        if band.info.kind != "band":
            raise TeleFMGError(ErrorCode.DEVICE_KIND, f"{args.port} is a {band.info.kind}, not a band")
        if args.glove:
            glove = open_device(args.glove)
            if glove.info.kind != "glove":
                raise TeleFMGError(ErrorCode.DEVICE_KIND, f"{args.glove} is a {glove.info.kind}, not a glove")
        rate = band.start(args.rate)  # the file stores what the device acknowledged
        if glove is not None:
            glove.start(rate)
        writer = RecordingWriter(
            args.out,
            append=args.append,
            force=args.force,
            user=_user(args),
            band_info=band.info.as_dict(),
            glove_info=glove.info.as_dict() if glove else None,
            rate_hz=rate,
            glove_calibration=cal.to_json() if cal else "",
        )
        with writer:
            if args.baseline_frames:
                print(f"relax your arm: capturing the baseline over {args.baseline_frames} frames", file=sys.stderr)
                base = band.capture_baseline(args.baseline_frames, args.max_spread)
                writer.write_baseline(base.id, base.mean, base.spread)
            counts = record_session(band, writer, duration_s, glove, cal, on_tick)
        counts["host_stats"] = band.stats.as_dict()
        return counts
    finally:
        for d in (glove, band):
            if d is not None:
                d.close()


def cmd_record(args: argparse.Namespace) -> int:
    from telefmg.progress import Progress
    from telefmg.selftest.store import warn_if_failed

    warn_if_failed(args.port)
    try:
        with Progress(args.duration, f"recording {args.out}") as bar:
            counts = _run_recording(args, args.duration, bar.update_to)
    except KeyboardInterrupt:
        print("stopped; the file holds everything up to the last flush", file=sys.stderr)
        return 130
    print(
        json.dumps(
            {
                "out": args.out,
                **{k: v for k, v in counts.items() if k != "host_stats"},
                "lost": counts["host_stats"]["frames_lost"],
                "crc_errors": counts["host_stats"]["crc_errors"],
            }
        )
    )
    return 0


def cmd_collect(args: argparse.Namespace) -> int:
    state = {"phase": -1}
    total = args.phase_s * len(PROTOCOL_PHASES)

    live = sys.stderr.isatty()  # a bar redrawn in place at a terminal; in a log, the phase lines only

    def on_tick(elapsed: float) -> None:
        k = min(int(elapsed // args.phase_s), len(PROTOCOL_PHASES) - 1)
        if k != state["phase"]:
            state["phase"] = k
            print(f"\n[{k + 1}/{len(PROTOCOL_PHASES)}] {PROTOCOL_PHASES[k][1]}", file=sys.stderr, flush=True)
        if live:
            done = int(30 * elapsed / total)
            bar = f"\r  [{'#' * done}{'.' * (30 - done)}] {elapsed:5.0f}/{total:.0f} s"
            print(bar, end="", file=sys.stderr, flush=True)

    counts = _run_recording(args, total, on_tick)
    print(file=sys.stderr)
    print(json.dumps({"out": args.out, "band": counts["band"], "labels": counts["labels"]}))
    return 0


def cmd_inspect(args: argparse.Namespace) -> int:
    from telefmg.recording.reader import list_sessions, open_recording, session_summary

    f = open_recording(args.file)
    try:
        summary = {
            "file": args.file,
            "format_version": int(f.attrs["format_version"]),
            "sessions": [session_summary(f, name) for name in list_sessions(f)],
        }
    finally:
        f.close()
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"{args.file}: TeleFMG recording v{summary['format_version']}, {len(summary['sessions'])} session(s)")
    for s in summary["sessions"]:
        extra = f", {s.get('labelled_frames', 0)} labelled" if "labelled_frames" in s else ", no glove"
        print(
            f"  {s['name']}: user {s['user'].get('name') or '?'}, {s['band_frames']} frames, "
            f"{s['duration_s']:.1f} s at {s['rate_hz']:.0f} Hz, {s.get('missing_frames', 0)} missing{extra}, "
            f"baselines {s['baseline_ids']}, {s['gaps']} gap(s)"
        )
    return 0


def cmd_glove_calibrate(args: argparse.Namespace) -> int:
    from telefmg.driver import open as open_device
    from telefmg.hand.glove import GloveCalibration
    from telefmg.hand.poses import REFERENCE_POSES

    lead_s, move_s = 2.0, 1.0
    with open_device(args.port) as glove:
        if glove.info.kind != "glove":
            raise TeleFMGError(ErrorCode.DEVICE_KIND, f"{args.port} is a {glove.info.kind}, not a glove")
        glove.start(50)
        t0 = time.time()
        print(f"get ready: {lead_s:.0f} s", file=sys.stderr)
        windows = {}
        t = lead_s
        for name in REFERENCE_POSES:
            windows[name] = (t0 + t + move_s + 0.4 * args.hold_s, t0 + t + move_s + 0.9 * args.hold_s)
            print(f"at {t:4.1f} s: make a {name.upper()} hand and hold it for {args.hold_s:.0f} s", file=sys.stderr)
            t += move_s + args.hold_s
        frames = glove.read(int(50 * (t + 0.5)), timeout=t + 3)
    pose_counts = {}
    for name, (a, b) in windows.items():
        sel = (frames.t_host >= a) & (frames.t_host <= b)
        if sel.sum() < 5:
            raise TeleFMGError(ErrorCode.TIMEOUT, f"too few glove frames while holding {name}; check the connection")
        pose_counts[name] = frames.raw[sel].mean(0)
    cal = GloveCalibration.from_poses(pose_counts)
    cal.save(args.out)
    print(args.out)
    return 0
