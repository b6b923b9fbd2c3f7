"""`telefmg view`: the live page, registered into the telefmg CLI through an entry point."""

from __future__ import annotations

import asyncio
import errno
import socket
import sys

from telefmg.cli.args import RATE_HZ, OldSpelling, whole
from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser(
        "view",
        help="a live web page of the band, the link, the model, the glove and the hand",
        description="Serves a local web page (printed on start) that updates live: the 4x7 grid, "
        "a strip chart, the link's health and its last 5 minutes, controls (start, stop, rate, baseline, "
        "recording), the recordings made (to download), the model's joint angles against the glove's over "
        "the last 10 s with their error and lag, and the robot hand in 3-D. Several tabs may watch at once.",
    )
    p.add_argument("--port", required=True, help="the band: a device path, any pyserial URL, or sim://")
    p.add_argument("--glove", default=None, help="the glove's port, to show its angles beside the model's")
    p.add_argument(
        "--model", default=None, help="ONNX model, or a shipped one by name: tcn_demo (the default), tcn_film"
    )
    p.add_argument("--no-model", action="store_true", help="run no model: the band, the link and the glove only")
    p.add_argument(
        "--on-device",
        action="store_true",
        help="show the band's own angles (the model it runs, telefmg upload-model): no model on the host",
    )
    p.add_argument("--hand", default="allegro", choices=["allegro", "five"], help="the hand drawn in 3-D")
    p.add_argument(
        "--sim-hand",
        action="store_true",
        help="also run teleop's MuJoCo hand on the commands and show the joints it reaches beside those commanded",
    )
    p.add_argument(
        "--rate", type=RATE_HZ, default=None, help="Hz to stream at (default: the model's, else the device's)"
    )
    p.add_argument("--http-port", type=whole(1, 65535, "a TCP port"), default=8050, help="the page's port")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="address to serve on (loopback unless you say otherwise: then anyone who reaches it and has the "
        "token controls the band)",
    )
    p.add_argument(
        "--out",
        "--data-dir",
        action=OldSpelling,
        old=("--data-dir",),
        default="telefmg-view",
        help="the one folder the page records and calibrates into (created; names from the page are plain "
        "file names inside it)",
    )
    p.add_argument(
        "--max-recording-mb",
        type=whole(1, 1 << 20, "a size in MB"),
        default=1024,
        help="a recording stops at this size",
    )
    p.add_argument(
        "--no-token",
        action="store_true",
        help="serve without the per-run token (a kiosk); any local program may then drive the band",
    )
    p.set_defaults(func=cmd_view)


def _check_http_port(host: str, port: int) -> None:
    """Before the band is opened: a port already taken (another `telefmg view`?) is said plainly."""
    with socket.socket() as s:
        try:
            s.bind((host, port))
        except OSError as e:
            if e.errno == errno.EADDRINUSE:
                raise TeleFMGError(
                    ErrorCode.PORT_BUSY,
                    f"http port {port} on {host} is in use (another telefmg view?); pick another with --http-port",
                ) from None
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"cannot serve on {host}:{port}: {e.strerror}") from None


def _access(args):
    from .access import Access, is_loopback, new_token

    loopback = is_loopback(args.host)
    if args.no_token and not loopback:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"--no-token serves only on loopback; on {args.host} the token is required"
        )
    if not loopback:
        print(
            f"telefmg view: warning: serving on {args.host}, not loopback: anyone who reaches this address "
            "and has the token controls the band",
            file=sys.stderr,
        )
    if args.no_token:
        print("telefmg view: warning: --no-token: any program on this machine may drive the band", file=sys.stderr)
    return Access(None if args.no_token else new_token(), loopback_only=loopback)


def cmd_view(args) -> int:
    from pathlib import Path

    from aiohttp import web

    from telefmg import open as open_device
    from telefmg.inference import (
        check_against_device,
        default_model_path,
        make_runner,
        model_file,
        stale_calibration_note,
    )

    from .hand_view import HandView
    from .monitor import Monitor
    from .server import make_app

    _check_http_port(args.host, args.http_port)
    access = _access(args)
    data_dir = Path(args.out).resolve()
    try:
        data_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"--out {args.out}: {e.strerror}") from None
    if args.model == "none":  # the old spelling of --no-model
        old_spelling = "telefmg: note: --model none is now --no-model; the old spelling goes in the next release"
        print(old_spelling, file=sys.stderr)
        args.no_model = True
    if args.on_device and args.model:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "--on-device shows the band's own model: leave out --model")
    model_path = None if args.no_model or args.on_device else str(model_file(args.model or default_model_path()))
    runner = None if model_path is None else make_runner(model_path)
    hand_view = HandView(args.hand, simulate=args.sim_hand)
    band = open_device(args.port)  # batched reads: the page redraws at 30 Hz, whatever the stream rate
    glove = None
    try:
        rate = args.rate or (int(runner.meta["sample_rate_hz"]) if runner else band.info.rate_default)
        if runner is not None:
            check_against_device(runner.meta, band.info, rate)
            note = stale_calibration_note(runner.meta)
            if note:
                print(note, file=sys.stderr)
        if args.glove:
            glove = open_device(args.glove)
            glove.start(min(rate, glove.info.rate_max))
        monitor = Monitor(
            band, runner, glove, model_path, max_recording_bytes=args.max_recording_mb << 20, on_device=args.on_device
        )
        monitor.start(args.rate if args.on_device else rate)
        hand_view.start(lambda: monitor.angles)
        query = "" if access.token is None else f"?token={access.token}"
        print(f"telefmg view: http://{args.host}:{args.http_port}/{query} (Ctrl-C to stop)", flush=True)
        print(f"telefmg view: recordings and calibrations go to {data_dir}", file=sys.stderr)
        monitor.startup.start()  # relax, then the baseline, with its countdown on the page
        web.run_app(
            make_app(monitor, access, data_dir, args.hand, hand_view),
            host=args.host,
            port=args.http_port,
            print=None,
            handle_signals=True,
            loop=asyncio.new_event_loop(),
        )
        monitor.close()
    except KeyboardInterrupt:
        pass
    finally:
        hand_view.close()
        for d in (glove, band):
            if d is not None:
                d.close()
    print("telefmg view: stopped", file=sys.stderr)
    return 0
