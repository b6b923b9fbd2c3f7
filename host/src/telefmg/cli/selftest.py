"""`telefmg selftest`: a hand-built band's bring-up check, with a verdict per sensor and where to probe."""

from __future__ import annotations

import argparse
import json
import sys

from telefmg.driver import open_band
from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["register"]


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "selftest",
        help="find a dead, shorted, swapped, noisy or intermittent sensor and a stuck bank, and name the wire",
        description="The band reads its inputs on its own (DIAG: every bank off, each bank alone, repeated "
        "samples, settle time), then prompts you: relax, fist, open wide and, with --press, press each cell "
        "in turn. Prints a verdict per sensor with its strap, row, column, analog pin and MOSFET gate pin "
        "(docs/HARDWARE.md). Exits 1 when the band fails. The emulator's faulty bands: "
        "sim://?scenario=selftest&hw=open:5,swap:3-17 (hil_sim/README.md).",
    )
    p.add_argument(
        "--port", required=True, help="the band: a device path, any pyserial URL, or sim:// for the emulator"
    )
    p.add_argument(
        "--press",
        action="store_true",
        help="also press each cell as it is named (finds swaps and dead cells; 19 s in all)",
    )
    p.add_argument("--passive", action="store_true", help="only the part that needs no person (under a second)")
    p.add_argument("--json", action="store_true", help="the whole report as one JSON object (for a hardware lab's CI)")
    p.set_defaults(func=cmd_selftest)


def cmd_selftest(args: argparse.Namespace) -> int:
    from telefmg.selftest import run_selftest
    from telefmg.selftest.store import remember

    if args.press and args.passive:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "--press needs the guided part: drop --passive")
    show = (lambda s: print(s, file=sys.stderr)) if args.json else print
    with open_band(args.port) as dev:
        report = run_selftest(dev, press=args.press, guided=not args.passive, show=show)
    remember(args.port, report)
    if args.json:
        print(json.dumps(report.as_dict()))
        return 0 if report.passed else 1
    for f in report.findings:
        mark = "FAIL" if f.fails else "note"
        print(f"{mark} {f.kind}: {f.where}\n     {f.evidence}\n     try: {f.fix}")
    bad = [s for s in report.sensors if s["verdict"] != "ok"]
    print(
        f"{28 - len(bad)} of 28 sensors ok" + (f"; distrust cells {report.distrusted()}" if report.distrusted() else "")
    )
    verdict = "passed" if report.passed else "FAILED"
    print(f"self-test {verdict} (passive {report.passive_s:.2f} s, guided {report.guided_s:.1f} s)")
    return 0 if report.passed else 1
