"""One file of another tool's data as named numeric columns: CSV (a header row, then one row a frame),
.npy (a 2-D array; its columns are named 0, 1, ...) or .npz (each 1-D array a column under its name,
each 2-D array columns NAME[0], NAME[1], ...). Empty cells read as NaN; text where a number belongs is
kept as a place (row, text) per column, so that only a column that is used refuses the file."""

from __future__ import annotations

import csv
import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["Table", "read_table", "TABLE_SUFFIXES", "bad_import"]

TABLE_SUFFIXES = (".csv", ".npy", ".npz")


def bad_import(path: Path | str, row: int | None, why: str, fix: str) -> TeleFMGError:
    """The one coded line of a refused import: the file, the row (1-based, the header is row 1), the fix."""
    where = f"{path}" + (f", row {row}" if row is not None else "")
    return TeleFMGError(ErrorCode.BAD_FILE, f"{where}: {why}; {fix}")


@dataclass
class Table:
    path: Path
    columns: list[str]
    values: np.ndarray  # (rows, columns) float64, NaN where a cell is empty or text
    rows: np.ndarray  # (rows,) each row's line in the file (CSV: the header is 1), for messages
    digest: str  # of the file's bytes: duplicated files are found by it
    text: dict[str, tuple[int, str]] = field(default_factory=dict)  # column -> first (row, text) not a number

    def column(self, name: str) -> np.ndarray:
        """A column that must be numeric: refused at the first text cell, naming it."""
        if name in self.text:
            row, cell = self.text[name]
            raise bad_import(
                self.path,
                row,
                f"column {name!r} holds text ({cell[:20]!r}) where a number belongs",
                "fix or delete that row, or leave the column out of --sensors/--labels",
            )
        return self.values[:, self.columns.index(name)]


def _digest(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _read_csv(path: Path) -> Table:
    with path.open(newline="", encoding="utf-8-sig") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if not header:
            raise bad_import(path, 1, "empty file, no header row", "export the table with its column names")
        header = [h.strip() for h in header]
        seen = {h for h in header if header.count(h) > 1}
        if seen:
            raise bad_import(path, 1, f"column name(s) {sorted(seen)} appear twice", "rename them in the header")
        out: list[list[float]] = []
        lines: list[int] = []
        text: dict[str, tuple[int, str]] = {}
        for line, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise bad_import(
                    path, line, f"{len(row)} cells in a {len(header)}-column table", "fix the row or its separators"
                )
            cells: list[float] = []
            for name, cell in zip(header, row):
                cell = cell.strip()
                try:
                    cells.append(float(cell) if cell else np.nan)
                except ValueError:
                    cells.append(np.nan)
                    text.setdefault(name, (line, cell))
            out.append(cells)
            lines.append(line)
    values = np.array(out, np.float64).reshape(len(out), len(header))
    return Table(path, header, values, np.array(lines, np.int64), _digest(path), text)


def _numeric(path: Path, name: str, a: np.ndarray) -> np.ndarray:
    if a.dtype.kind not in "iufb":
        raise bad_import(path, None, f"array {name!r} is {a.dtype}, not numbers", "save numeric arrays only")
    return a.astype(np.float64)


def _load(path: Path, saver: str) -> Any:
    """np.load without pickles, a file it cannot read refused naming the saver to use."""
    try:
        return np.load(path, allow_pickle=False)
    except (ValueError, OSError) as e:
        raise bad_import(
            path, None, f"not a readable {path.suffix.lower()} ({e})", f"save it with numpy.{saver}, no object arrays"
        ) from None


def _read_npy(path: Path) -> Table:
    a = _load(path, "save")
    if a.ndim != 2:
        raise bad_import(path, None, f"a {a.ndim}-D array; one frame a row needs 2-D", "reshape to (frames, columns)")
    values = _numeric(path, "array", a)
    return Table(path, [str(i) for i in range(a.shape[1])], values, np.arange(len(a)), _digest(path))


def _read_npz(path: Path) -> Table:
    with _load(path, "savez") as z:
        names, cols = [], []
        length = None
        for key in z.files:
            a = z[key]
            if a.ndim not in (1, 2):
                raise bad_import(path, None, f"array {key!r} is {a.ndim}-D", "save (frames,) or (frames, n) arrays")
            if length is not None and len(a) != length:
                raise bad_import(
                    path, None, f"array {key!r} has {len(a)} rows, the others {length}", "save equal lengths"
                )
            length = len(a)
            v = _numeric(path, key, a)
            if a.ndim == 1:
                names.append(key)
                cols.append(v)
            else:
                names += [f"{key}[{i}]" for i in range(a.shape[1])]
                cols += list(v.T)
    if not cols:
        raise bad_import(path, None, "no arrays in it", "save the sensors and labels into it")
    return Table(path, names, np.stack(cols, 1), np.arange(len(cols[0])), _digest(path))


def read_table(path: Path | str) -> Table:
    path = Path(path)
    if not path.is_file():
        raise bad_import(path, None, "no such file", "check the path")
    suffix = path.suffix.lower()
    if suffix == ".csv":
        return _read_csv(path)
    if suffix == ".npy":
        return _read_npy(path)
    if suffix == ".npz":
        return _read_npz(path)
    raise bad_import(
        path, None, f"{suffix or 'no suffix'} is not a table this reads", f"give {', '.join(TABLE_SUFFIXES)}"
    )
