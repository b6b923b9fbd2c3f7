"""`telefmg upload-model`: a model blob sent to the band, which then runs it (`infer --on-device`)."""

from __future__ import annotations

import argparse
import json
import sys
import time

__all__ = ["register"]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "upload-model", help="send a model blob (telefmg export --on-device) to the band, which then runs it"
    )
    p.add_argument(
        "--port", required=True, help="the band: a device path, any pyserial URL, or sim:// for the emulator"
    )
    p.add_argument("--model", required=True, help="MODEL.fmgm from `telefmg export --on-device`")
    p.set_defaults(func=cmd_upload_model)


def cmd_upload_model(args: argparse.Namespace) -> int:
    from telefmg.driver import open_band, read_blob

    blob = read_blob(args.model)
    with open_band(args.port) as band:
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
