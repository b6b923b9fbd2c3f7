"""`telefmg import`: other tools' FMG data (CSV, .npy, .npz) as a TeleFMG recording."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telefmg.errors import ErrorCode, TeleFMGError

from .args import number

if TYPE_CHECKING:
    from telefmg.importing import ImportSpec, Preset

__all__ = ["register"]

RATE = number(above=0, hi=100000, what="a rate in Hz")


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    from telefmg.importing import PRESETS
    from telefmg.importing.spec import BY_CHOICES

    p = sub.add_parser(
        "import",
        help="turn CSV, .npy or .npz files of any FMG band into a TeleFMG recording (docs/RECORDING.md)",
        description="Reads each file (folders: every table file in them), picks the sensor and label columns, "
        "places the sensors on their grid, and writes one recording that train, benchmark, evaluate, ladder and "
        "external-check read with its own labels. The traps of other tools' data (rows without labels, units "
        "that change between files, dead channels, duplicated files, clock resets) are reported, never "
        "silently fixed; a missing column, text in a used column, a label that never moves or two rates in "
        "one session refuse the import with one line naming the file, the row and the fix. Column selections "
        "are comma-separated names, globs (R*C*), numbered ranges (fsr1..fsr32) or 0-based indices (3:35). "
        "Presets: " + "; ".join(f"{k}: {v.about}" for k, v in PRESETS.items()) + ".",
    )
    p.add_argument("inputs", nargs="+", metavar="FILE_OR_FOLDER", help="tables (.csv, .npy, .npz) or folders of them")
    p.add_argument("--out", required=True, help="the recording to write (.h5)")
    p.add_argument("--preset", choices=sorted(PRESETS), help="a known data set's settings (the options below override)")
    p.add_argument("--sensors", help="the sensor columns (e.g. 'R*C*', 'fsr1..fsr32', '0:12')")
    p.add_argument("--labels", help="the label columns, any count and unit (e.g. 'elbow_x,elbow_y,wrist_x')")
    p.add_argument("--grid", help="RxC, flat, or auto (default: R<r>C<c> names place their cells, others are flat)")
    p.add_argument("--label-units", help="one unit for all labels or one per label: deg, rad, m, cm, mm, N, ...")
    p.add_argument("--time", help="the time column (default 'timestamp' or 'time' when the file has one)")
    p.add_argument("--time-unit", choices=["s", "ms", "us"], help="the time column's unit (default s)")
    p.add_argument("--rate", type=RATE, help="rows are evenly spaced at this rate (no time column)")
    p.add_argument("--session-by", help=f"what marks a session: {', '.join(BY_CHOICES[:3])} (default file)")
    p.add_argument("--user-by", help=f"what marks a user: {', '.join(BY_CHOICES)} (default folder)")
    p.add_argument("--baseline", choices=["none", "quiet"], help="subtract each session's quiet median (default none)")
    p.add_argument("--label-scale", choices=["none", "zscore"], help="z-score each session's labels (default none)")
    p.add_argument("--force", action="store_true", help="overwrite --out")
    p.add_argument("--json", action="store_true", help="the sessions and findings as one JSON object")
    p.set_defaults(func=cmd_import)


def _spec(args: argparse.Namespace, inputs: list[Path]) -> tuple[ImportSpec, Preset | None]:
    from telefmg.importing import ImportSpec, preset
    from telefmg.importing.table import read_table

    chosen = preset(args.preset) if args.preset else None
    given = {
        "sensors": args.sensors,
        "labels": args.labels,
        "grid": args.grid,
        "label_units": args.label_units,
        "time": args.time,
        "time_unit": args.time_unit,
        "rate_hz": args.rate,
        "session_by": args.session_by,
        "user_by": args.user_by,
        "baseline": args.baseline,
        "label_scale": args.label_scale,
    }
    if chosen is not None:
        spec = chosen.spec.with_overrides(**given)
    else:
        if not args.sensors or not args.labels:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "give --sensors and --labels (or a --preset)")
        spec = ImportSpec(sensors=args.sensors, labels=args.labels).with_overrides(**given)
    if args.rate is not None:
        spec = spec.with_overrides(time="")
    elif not spec.time:  # a time column by its usual name, else the rate must be given
        from telefmg.importing.pieces import table_files

        columns = read_table(table_files(inputs)[0]).columns
        found = next((c for c in ("timestamp", "time", "t") if c in columns), "")
        if not found:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT, "no 'timestamp' or 'time' column: give --time COLUMN or --rate HZ"
            )
        spec = spec.with_overrides(time=found)
    return spec, chosen


def cmd_import(args: argparse.Namespace) -> int:
    from telefmg.importing import import_tables, write_imported

    inputs = [Path(p) for p in args.inputs]
    if Path(args.out).exists() and not args.force:  # before the reading, not after it
        raise TeleFMGError(ErrorCode.FILE_EXISTS, f"{args.out} exists; give another --out or --force to overwrite")
    spec, chosen = _spec(args, inputs)
    result = import_tables(inputs, spec, chosen)
    out = write_imported(args.out, result.sessions, result.findings, force=args.force, preset=args.preset or "")
    sessions: list[dict[str, Any]] = [
        {
            "session": f"session_{i:03d}",
            "name": s.name,
            "user": s.user,
            "frames": len(s.raw),
            "rate_hz": round(s.rate_hz, 3),
            "grid": list(s.grid),
            "labels": dict(zip(s.label_names, s.label_units)),
            "dead": s.dead,
        }
        for i, s in enumerate(result.sessions)
    ]
    findings = [{"kind": f.kind, "file": f.file, "message": f.message} for f in result.findings]
    if args.json:
        print(json.dumps({"out": str(out), "sessions": sessions, "findings": findings}))
        return 0
    for f in result.findings:
        print(f"{f.kind}: {f.file}: {f.message}")
    users = sorted({s["user"] for s in sessions})
    grid = sessions[0]["grid"]
    labels = ", ".join(f"{k} ({u or 'no unit'})" for k, u in sessions[0]["labels"].items())
    print(
        f"{out}: {len(sessions)} session(s) of {len(users)} user(s) ({', '.join(users)}), "
        f"a {grid[0]}x{grid[1]} grid, labels {labels}"
    )
    return 0
