"""`telefmg view`: the live page, registered into the telefmg CLI through an entry point."""

from __future__ import annotations

import asyncio
import errno
import socket
import sys

from telefmg.cliargs import RATE_HZ, whole
from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser(
        "view",
        help="a live web page of the band, the link, the model, the glove and the hand",
        description="Serves a local web page (printed on start) that updates live: the 4x7 grid, "
        "a strip chart, link health, controls (start, stop, rate, baseline, recording), the model's "
        "and the glove's joint angles and the hand. Several tabs may watch at once.",
    )
    p.add_argument("--port", required=True, help="the band: a device path, any pyserial URL, or sim://")
    p.add_argument("--glove", default=None, help="the glove's port, to show its angles beside the model's")
    p.add_argument("--model", default=None, help="ONNX model (default: the shipped TCN; 'none' for no model)")
    p.add_argument("--hand", default="allegro", choices=["allegro", "five"], help="the hand drawn")
    p.add_argument(
        "--rate", type=RATE_HZ, default=None, help="Hz to stream at (default: the model's, else the device's)"
    )
    p.add_argument("--http-port", type=whole(1, 65535, "a TCP port"), default=8050, help="the page's port")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (loopback unless you say otherwise)")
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


def cmd_view(args) -> int:
    from aiohttp import web

    from telefmg import open as open_device
    from telefmg.inference import check_against_device, default_model_path, make_runner, stale_calibration_note

    from .monitor import Monitor
    from .server import make_app

    _check_http_port(args.host, args.http_port)
    model_path = None if args.model == "none" else str(args.model or default_model_path())
    runner = None if model_path is None else make_runner(model_path)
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
        monitor = Monitor(band, runner, glove, model_path)
        band.start(rate)
        print(f"telefmg view: http://{args.host}:{args.http_port}/ (Ctrl-C to stop)", flush=True)
        web.run_app(
            make_app(monitor, args.hand),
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
        for d in (glove, band):
            if d is not None:
                d.close()
    print("telefmg view: stopped", file=sys.stderr)
    return 0
