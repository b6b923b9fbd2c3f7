"""Which rows of a table are which session and user, and their clock: the marks (--session-by,
--user-by), the time column or rate, a clock that runs backwards, and a session's rate, refused when
it holds two."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .spec import TIME_UNITS, ImportSpec
from .table import TABLE_SUFFIXES, Table, bad_import

__all__ = ["Piece", "pieces", "clock", "split_resets", "check_rate", "rate_of", "table_files", "RATE_RUN", "RATE_RATIO"]

RATE_RUN, RATE_RATIO = 16, 1.5  # frames a rate is read over; rates this far apart are two


def table_files(paths: list[Path]) -> list[Path]:
    """The files to read: each file given, and every table file under each folder given (sorted)."""
    out: list[Path] = []
    for p in paths:
        if p.is_dir():
            found = sorted(f for f in p.rglob("*") if f.suffix.lower() in TABLE_SUFFIXES and f.is_file())
            if not found:
                raise bad_import(
                    p, None, f"no {', '.join(TABLE_SUFFIXES)} files in this folder", "give the data's folder"
                )
            out += found
        else:
            out.append(p)
    return out


@dataclass
class Piece:
    """Rows of one table that belong to one session."""

    table: Table
    index: np.ndarray
    name: str
    user: str


def _by(table: Table, how: str, what: str) -> list[tuple[str, np.ndarray]]:
    kind, _, arg = how.partition(":")
    every = np.arange(len(table.values))
    if kind == "file":
        return [(table.path.stem, every)]
    if kind == "folder":
        return [(table.path.parent.name or table.path.stem, every)]
    if kind == "name":
        return [(arg, every)]
    if arg not in table.columns:
        raise bad_import(table.path, 1, f"no column {arg!r} marks the {what}", f"fix --{what}-by column:NAME")
    values = table.values[:, table.columns.index(arg)]
    if arg in table.text:  # text values (names) are fine for a marker: group by the cells' text
        return _by_text(table, arg, what)
    out = []
    for v in dict.fromkeys(values[np.isfinite(values)].tolist()):
        out.append((f"{arg}={v:g}", every[values == v]))
    if np.isnan(values).any():
        row = int(table.rows[np.argmax(np.isnan(values))])
        raise bad_import(table.path, row, f"the {what} column {arg!r} is empty here", "fill it in every row")
    return out


def _by_text(table: Table, column: str, what: str) -> list[tuple[str, np.ndarray]]:
    import csv

    with table.path.open(newline="", encoding="utf-8-sig") as f:
        reader = csv.reader(f)
        header = [h.strip() for h in next(reader)]
        k = header.index(column)
        cells = {
            line: row[k].strip() for line, row in enumerate(reader, start=2) if row and any(c.strip() for c in row)
        }
    names = [cells[int(r)] for r in table.rows]
    if "" in names:
        row = int(table.rows[names.index("")])
        raise bad_import(table.path, row, f"the {what} column {column!r} is empty here", "fill it in every row")
    every = np.arange(len(names))
    arr = np.array(names)
    return [(n, every[arr == n]) for n in dict.fromkeys(names)]


def pieces(table: Table, spec: ImportSpec) -> list[Piece]:
    sessions = _by(table, spec.session_by, "session")
    users = _by(table, spec.user_by, "user")
    user_of = np.empty(len(table.values), object)
    for name, idx in users:
        user_of[idx] = name
    out = []
    for name, idx in sessions:
        names = set(user_of[idx].tolist())
        if len(names) > 1:
            raise bad_import(
                table.path,
                int(table.rows[idx[0]]),
                f"session {name} holds rows of users {sorted(names)}",
                "mark sessions so that each belongs to one user",
            )
        out.append(Piece(table, idx, name, str(user_of[idx[0]])))
    return out


def clock(table: Table, spec: ImportSpec, index: np.ndarray) -> np.ndarray:
    if not spec.time:
        return index.astype(np.float64) / spec.rate_hz
    if spec.time not in table.columns:
        raise bad_import(
            table.path, 1, f"no time column {spec.time!r}", "give --time COLUMN, or --rate HZ for evenly spaced rows"
        )
    t: np.ndarray = table.column(spec.time)[index] * TIME_UNITS[spec.time_unit]
    if np.isnan(t).any():
        row = int(table.rows[index[np.argmax(np.isnan(t))]])
        raise bad_import(table.path, row, f"no time in column {spec.time!r}", "fill it in, or drop the row")
    return t


def split_resets(t: np.ndarray) -> list[np.ndarray]:
    """Positions of each run of a clock that never goes backwards."""
    cuts = np.flatnonzero(np.diff(t) < 0) + 1
    return np.split(np.arange(len(t)), cuts)


def check_rate(path: Path, rows: np.ndarray, t: np.ndarray) -> None:
    """Refuse a session that holds two steady rates: a quarter of its frames or more, in runs, away from
    the session's own rate by RATE_RATIO and steady among themselves (a start-up burst is neither)."""
    dt = np.diff(t)
    if len(dt) < 4 * RATE_RUN:
        return
    with np.errstate(divide="ignore"):
        rate = np.median(np.lib.stride_tricks.sliding_window_view(1.0 / np.maximum(dt, 1e-12), RATE_RUN), 1)
    bins = np.round(np.log(rate) / np.log(1.1))  # 10 % wide
    values, counts = np.unique(bins, return_counts=True)
    main = float(np.median(rate[bins == values[np.argmax(counts)]]))  # the commonest rate
    off = (rate > RATE_RATIO * main) | (rate < main / RATE_RATIO)
    if off.sum() < 0.25 * len(rate):
        return
    other = float(np.median(rate[off]))
    if np.mean(np.abs(rate[off] / other - 1) < 0.2) < 0.8:
        return
    at = int(np.argmax(off != off[0]))  # where the first rate gives way to the second
    first, second = (other, main) if off[0] else (main, other)
    raise bad_import(
        path,
        int(rows[min(at + RATE_RUN // 2, len(rows) - 1)]),
        f"two rates in one session: {first:.3g} Hz, then {second:.3g} Hz from about here",
        "split the file where the rate changes (or mark sessions with --session-by column:NAME)",
    )


def rate_of(t: np.ndarray) -> float:
    dt = np.diff(t)
    return float(1.0 / np.median(dt[dt > 0])) if (dt > 0).any() else 0.0
