"""`telefmg devices | info | baseline | stream`."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from telefmg.driver import Device, Frames, HostStats
from telefmg.driver.info import RELAXED_FRAMES, RELAXED_MAX_SPREAD

from .args import COUNT, FRAMES, RATE_HZ, SPREAD, OldSpelling

__all__ = ["register"]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("devices", help="list serial ports, marking Teensy boards")
    p.add_argument("--json", action="store_true", help="one JSON list instead of a table")
    p.set_defaults(func=cmd_devices)

    p = sub.add_parser("info", help="print a device's INFO (kind, protocol, grid, sensor map)")
    p.add_argument(
        "--port", required=True, help="the band or glove: a device path, any pyserial URL, or sim:// for the emulator"
    )
    p.add_argument("--json", action="store_true", help="JSON instead of a table")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser("baseline", help="capture a relaxed-arm baseline (keep the arm still)")
    p.add_argument(
        "--port", required=True, help="the band or glove: a device path, any pyserial URL, or sim:// for the emulator"
    )
    p.add_argument(
        "--baseline-frames",
        "--frames",
        action=OldSpelling,
        old=("--frames",),
        type=FRAMES,
        default=RELAXED_FRAMES,
        help="relaxed-arm scans to average, 1..4096",
    )
    p.add_argument(
        "--max-spread", type=SPREAD, default=RELAXED_MAX_SPREAD, help="largest peak-to-peak counts allowed per channel"
    )
    p.add_argument("--rate", type=RATE_HZ, default=None, help="Hz to scan at while capturing (default: the device's)")
    p.add_argument("--json", action="store_true", help="the baseline as JSON (id, frames, mean, spread)")
    p.set_defaults(func=cmd_baseline)

    p = sub.add_parser("stream", help="print frames as a table, CSV or JSON lines")
    p.add_argument(
        "--port", required=True, help="the band or glove: a device path, any pyserial URL, or sim:// for the emulator"
    )
    p.add_argument("--rate", type=RATE_HZ, default=None, help="Hz (default: the device's own, 40)")
    p.add_argument("--count", type=COUNT, default=None, help="stop after N frames (default: until Ctrl-C)")
    p.add_argument("--raw", action="store_true", help="print raw counts only")
    p.add_argument("--format", default="table", choices=["table", "csv", "jsonl"], help="output format")
    p.add_argument("--lsl", action="store_true", help="also publish an LSL outlet (needs pylsl)")
    p.add_argument("--stats", action="store_true", help="print host and device counters to stderr at the end")
    p.set_defaults(func=cmd_stream)


def cmd_devices(args: argparse.Namespace) -> int:
    from telefmg.driver.transport import list_ports

    ports = list_ports()
    if args.json:
        print(json.dumps(ports))
        return 0
    if not ports:
        print("no serial ports found; `telefmg sim` starts an emulated band")
    for p in ports:
        mark = "  [Teensy]" if p["teensy"] else ""
        print(f"{p['device']}\t{p['vid_pid']}\t{p['description']}{mark}")
    return 0


def _open(port: str, **kw: Any) -> Device:
    from telefmg.driver import open as open_device

    return open_device(port, **kw)


def cmd_info(args: argparse.Namespace) -> int:
    from telefmg.selftest.store import last_result

    with _open(args.port) as dev:
        d = dev.info.as_dict()
    last = last_result(args.port)
    if last is not None:  # what the last self-test of this port said: which cells to distrust
        d["selftest"] = {k: last.get(k) for k in ("passed", "when", "distrusted_cells")}
    if args.json:
        print(json.dumps(d))
        return 0
    for k, v in d.items():
        if k != "sensor_map":
            print(f"{k:18} {v}")
    print("sensor map (channel: bank input row col):")
    for s in d["sensor_map"]:
        print(f"  {s['channel']:2}: {s['bank']:3} {s['input']:2} {s['row']} {s['col']}")
    return 0


def cmd_baseline(args: argparse.Namespace) -> int:
    with _open(args.port) as dev:
        dev.start(args.rate)
        base = dev.capture_baseline(args.baseline_frames, args.max_spread)
        out = {"id": base.id, "frames": base.frames, "mean": base.mean.tolist(), "spread": base.spread.tolist()}
    if args.json:
        print(json.dumps(out))
    else:
        worst = max(out["spread"])
        print(f"baseline {out['id']} captured over {args.baseline_frames} frames; worst spread {worst:.0f} counts")
    return 0


class _Printer:
    def __init__(self, fmt: str, raw_only: bool, n: int) -> None:
        self.fmt, self.raw_only, self.n = fmt, raw_only, n
        self.out = sys.stdout

    def header(self) -> None:
        if self.fmt == "table":
            kind = "raw" if self.raw_only else "cal"
            self.out.write(
                f"{'seq':>8} {'t_dev_s':>10}  " + " ".join(f"{kind}{i}".rjust(5) for i in range(self.n)) + "\n"
            )
        if self.fmt == "csv":
            cols = ["seq", "t_device_us", "t_host", "flags"] + [f"raw{i}" for i in range(self.n)]
            if not self.raw_only:
                cols += [f"cal{i}" for i in range(self.n)]
            self.out.write(",".join(cols) + "\n")

    def rows(self, frames: Frames) -> None:
        lines = []
        for i in range(len(frames)):
            r = frames.row(i)
            if self.fmt == "jsonl":
                if self.raw_only:
                    r.pop("calibrated")
                lines.append(json.dumps(r))
            elif self.fmt == "csv":
                vals = [r["seq"], r["t_device_us"], f"{r['t_host']:.6f}", r["flags"]] + r["raw"]
                if not self.raw_only:
                    vals += [f"{x:.1f}" for x in r["calibrated"]]
                lines.append(",".join(map(str, vals)))
            else:
                vals = r["raw"] if self.raw_only else [round(x) for x in r["calibrated"]]
                lines.append(f"{r['seq']:8d} {r['t_device_us'] / 1e6:10.4f}  " + " ".join(f"{v:5d}" for v in vals))
        self.out.write("\n".join(lines) + "\n")
        self.out.flush()


class _DropWarner:
    """One line on stderr per burst of frames the device dropped (a burst ends at a read without)."""

    def __init__(self, stats: HostStats) -> None:
        self.stats, self.seen, self.burst = stats, 0, 0

    def check(self) -> None:
        new = self.stats.device_dropped - self.seen
        self.seen = self.stats.device_dropped
        if new > 0 and self.burst == 0:
            print(
                f"telefmg: warning: the device dropped {new} frame(s): the link is full or the host reads "
                "too slowly (see --stats)",
                file=sys.stderr,
            )
        self.burst = new


def cmd_stream(args: argparse.Namespace) -> int:
    outlet = None
    with _open(args.port) as dev:
        rate = dev.start(args.rate)
        if args.lsl:
            from telefmg.recording.lsl import make_outlet

            outlet = make_outlet(dev.info, rate)
        printer = _Printer(args.format, args.raw, dev.info.n)
        printer.header()
        drops = _DropWarner(dev.stats)
        left = args.count
        try:
            while left is None or left > 0:
                frames = dev.read(1 if left is None else min(left, 64), timeout=0.5)
                parts = [frames, dev.read_available()] if left is None else [frames]
                for part in parts:
                    if len(part):
                        printer.rows(part)
                        if outlet is not None:
                            outlet.push(part)
                        if left is not None:
                            left -= len(part)
                drops.check()
        except KeyboardInterrupt:
            pass
        if args.stats:
            print(json.dumps({"host": dev.stats.as_dict(), "device": dev.device_stats()}), file=sys.stderr)
    return 0
