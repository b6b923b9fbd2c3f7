"""What an import reads from each file: which columns are sensors and labels, the grid, the clock, how
sessions and users are marked, and what is done to the values (a baseline, per-session z-scores).
Column selections (`--sensors`, `--labels`) are comma-separated items, each an exact name, a glob
(`R*C*`, `label_*`), a numbered range (`fsr1..fsr32`) or 0-based column indices (`3:35`, end left out)."""

from __future__ import annotations

import fnmatch
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from telefmg.errors import ErrorCode, TeleFMGError

from .table import Table, bad_import

__all__ = ["ImportSpec", "select_columns", "grid_of", "parse_grid", "TIME_UNITS", "BY_CHOICES"]

TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
BY_CHOICES = ("file", "folder", "column:NAME", "name:TEXT")
BASELINES = ("none", "quiet")
LABEL_SCALES = ("none", "zscore")
_RANGE = re.compile(r"^(?P<prefix>.*?)(?P<a>\d+)\.\.(?P=prefix)?(?P<b>\d+)$")
_INDICES = re.compile(r"^(?P<a>\d*):(?P<b>\d*)$")
_CELL = re.compile(r"^R(\d+)C(\d+)$")


@dataclass(frozen=True)
class ImportSpec:
    sensors: str
    labels: str
    grid: str = "auto"  # RxC, flat, or auto (R<r>C<c> names place their cells; otherwise flat)
    label_units: str = ""  # one unit for every label, or one per label, comma-separated ("" unknown)
    time: str = ""  # the time column; "" with rate set: rows are evenly spaced
    time_unit: str = "s"
    rate_hz: float = 0.0
    session_by: str = "file"
    user_by: str = "folder"
    baseline: str = "none"  # quiet: minus the median of each session's quietest 10 % of frames
    label_scale: str = "none"  # zscore: each label standardised over its session
    preset: str = ""

    def checked(self) -> ImportSpec:
        for what, value, choices in (
            ("--time-unit", self.time_unit, tuple(TIME_UNITS)),
            ("--baseline", self.baseline, BASELINES),
            ("--label-scale", self.label_scale, LABEL_SCALES),
        ):
            if value not in choices:
                raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"{what} {value!r}: choose from {', '.join(choices)}")
        for what, value in (("--session-by", self.session_by), ("--user-by", self.user_by)):
            kind, _, arg = value.partition(":")
            if kind not in ("file", "folder", "column", "name") or (kind in ("column", "name")) != bool(arg):
                raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"{what} {value!r}: give one of {', '.join(BY_CHOICES)}")
        if self.session_by.startswith("name:"):
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "--session-by name:TEXT would make one session of every file")
        if not self.time and self.rate_hz <= 0:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "no clock: give --time COLUMN (and --time-unit) or --rate HZ")
        if self.time and self.rate_hz > 0:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "give --time or --rate, not both")
        parse_grid(self.grid, None)
        return self

    def with_overrides(self, **changes: Any) -> ImportSpec:
        return replace(self, **{k: v for k, v in changes.items() if v is not None})

    def units_for(self, n_labels: int) -> list[str]:
        units = [u.strip() for u in self.label_units.split(",")] if self.label_units else [""]
        if len(units) == 1:
            return units * n_labels
        if len(units) != n_labels:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                f"--label-units names {len(units)} units for {n_labels} labels: give one or {n_labels}",
            )
        return units


def _match(item: str, columns: list[str]) -> list[str]:
    if item in columns:
        return [item]
    m = _INDICES.match(item)
    if m:
        a, b = int(m["a"] or 0), int(m["b"] or len(columns))
        return columns[a:b]
    m = _RANGE.match(item)
    if m:
        names = [f"{m['prefix']}{i}" for i in range(int(m["a"]), int(m["b"]) + 1)]
        return [n for n in names if n in columns] if all(n in columns for n in names) else []
    if any(ch in item for ch in "*?["):
        return [c for c in columns if fnmatch.fnmatchcase(c, item)]
    return []


def select_columns(table: Table, selection: str, what: str, option: str) -> list[str]:
    """The columns a selection names, in its order (a glob's in the file's order); refused when an item
    matches nothing, naming the columns the file has."""
    out: list[str] = []
    for item in (s.strip() for s in selection.split(",")):
        if not item:
            continue
        found = _match(item, table.columns)
        if not found:
            have = ", ".join(table.columns[:12]) + (" ..." if len(table.columns) > 12 else "")
            raise bad_import(table.path, 1, f"no {what} column matches {item!r} (the file has {have})", f"fix {option}")
        out += [c for c in found if c not in out]
    if not out:
        raise bad_import(table.path, 1, f"no {what} columns selected", f"give {option}")
    return out


def parse_grid(text: str, n: int | None) -> tuple[int, int] | None:
    """RxC (or flat: 1xN) checked against n sensors; None for auto."""
    if text == "auto":
        return None
    if text == "flat":
        return (1, n or 1)
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m or int(m[1]) < 1 or int(m[2]) < 1:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"--grid {text!r}: give ROWSxCOLS (e.g. 4x16), flat or auto")
    return int(m[1]), int(m[2])


def grid_of(spec: ImportSpec, sensors: list[str], path: Path) -> tuple[tuple[int, int], list[str]]:
    """The grid and the sensors in its row-major order. auto: R<r>C<c> names place their cells (every
    cell present), any other names make a flat grid in the selection's order."""
    given = parse_grid(spec.grid, len(sensors))
    if given is None:
        cells = [_CELL.match(s) for s in sensors]
        if not all(cells):
            return (1, len(sensors)), sensors
        placed = {(int(m[1]), int(m[2])): s for m, s in zip(cells, sensors) if m}
        rows, cols = max(r for r, _ in placed) + 1, max(c for _, c in placed) + 1
        if len(placed) != rows * cols:
            raise bad_import(
                path, 1, f"the R<r>C<c> sensor names leave cells of a {rows}x{cols} grid empty", "give --grid"
            )
        return (rows, cols), [placed[(r, c)] for r in range(rows) for c in range(cols)]
    if given[0] * given[1] != len(sensors):
        raise bad_import(
            path,
            1,
            f"--grid {spec.grid} holds {given[0] * given[1]} cells, not the {len(sensors)} sensors",
            "fix --grid or --sensors",
        )
    return given, sensors
