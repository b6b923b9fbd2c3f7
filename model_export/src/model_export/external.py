"""Importer for external grid FMG recordings: OpenMuscle FlexGrid CSVs (timestamp, R<r>C<c> raw
12-bit counts, label_0..label_k), following the traps the dataset's own README lists:
- rows whose label cells are empty carry no label (the labeller's packets land on some grid frames
  only) and are dropped; a row of zeros is a real pose (a fist in the 0..1 sessions), kept;
- units change between sessions: raw labeller counts (about 1000..2000) or 0..1 with rest 1.0 and a
  fist 0.0; the 0..1 ones are turned so that more means more flexed, then every session's labels are
  z-scored;
- sessions that cannot teach or test anything are skipped with the reason: under 50 labelled rows,
  labels that never move, a blank grid, a grid with only one row live;
- a per-session baseline (median of the session's quietest 10 % of frames) is subtracted, or (for
  comparison) nothing, or each cell is standardised over its session.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .data import Session, spread_floor
from .donning import donning_stats, standardise

__all__ = ["load_flexgrid_csv", "load_flexgrid_dir", "Skipped", "MIN_ROWS", "INPUT_NORMS"]

# per-session input normalisation: raw counts, the paper's relaxed baseline subtracted, each cell
# standardised over the session (its spread floored like the models' normaliser), or standardised by
# the session's first minute only (the unsupervised donning adaptation, donning.py: causal after it)
INPUT_NORMS = ("none", "baseline", "standardise", "first_minute")

_CELL = re.compile(r"^R(\d+)C(\d+)$")
MIN_ROWS = 50
STILL_LABEL_SHARE = 0.01  # labels whose sd stays under 1 % of their unit range never moved
BLANK_CELLS, BLANK_SHARE = 4, 0.5  # a grid with under 4 non-zero cells in half its frames is blank


@dataclass(frozen=True)
class Skipped:
    name: str
    reason: str


def _read(path: Path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            return None
        matches = [(i, _CELL.match(h)) for i, h in enumerate(header)]
        cells = [(i, int(m.group(1)), int(m.group(2))) for i, m in matches if m]
        labels = [i for i, h in enumerate(header) if h.startswith("label_")]
        if not cells or not labels or "timestamp" not in header:
            raise TeleFMGError(ErrorCode.BAD_FILE, f"{path} is not a FlexGrid CSV (timestamp, R0C0.., label_0..)")
        ts_i = header.index("timestamp")
        xs, ys, ts = [], [], []
        for row in reader:
            try:
                label_row = [float(row[i]) for i in labels]
                cell_row = [float(row[i]) for i, _, _ in cells]
                t = float(row[ts_i])
            except (ValueError, IndexError):
                continue  # empty label cells: no labeller packet for this grid frame
            xs.append(cell_row)
            ys.append(label_row)
            ts.append(t)
    return cells, np.array(xs, np.float32), np.array(ys, np.float32), np.array(ts)


def load_flexgrid_csv(path: str | Path, input_norm: str = "baseline") -> Session | Skipped:
    if input_norm not in INPUT_NORMS:
        raise ValueError(f"input_norm {input_norm!r} is not one of {INPUT_NORMS}")
    path = Path(path)
    read = _read(path)
    if read is None or len(read[1]) < MIN_ROWS:
        return Skipped(path.stem, f"under {MIN_ROWS} labelled rows")
    cells, flat, y, ts = read
    rows_n = max(r for _, r, _ in cells) + 1
    cols_n = max(c for _, _, c in cells) + 1
    normalised = float(np.nanmax(np.abs(y))) <= 1.5  # else raw labeller counts
    unit_range = 1.0 if normalised else 1000.0
    if float(y.std(0).max()) < STILL_LABEL_SHARE * unit_range:
        return Skipped(
            path.stem, f"labels never move (sd {y.std(0).max():.3g} in {'0..1' if normalised else 'counts'})"
        )
    live = (flat != 0).sum(1)
    if float(np.mean(live < BLANK_CELLS)) > BLANK_SHARE:
        return Skipped(path.stem, f"blank grid (under {BLANK_CELLS} non-zero cells in most frames)")
    if float(np.median(live)) <= cols_n:
        return Skipped(path.stem, f"only one row of the {rows_n}x{cols_n} grid live")
    if normalised:
        y = 1.0 - y  # rest 1.0, fist 0.0 there: flexion up, as in the count sessions' z-scores below
    x = np.zeros((len(flat), rows_n, cols_n), np.float32)
    for k, (_, r, c) in enumerate(cells):
        x[:, r, c] = flat[:, k]
    if input_norm == "baseline":
        activity = np.abs(np.diff(flat, axis=0, prepend=flat[:1])).sum(1)
        quiet = activity <= np.quantile(activity, 0.1)
        x = x - np.median(x[quiet], axis=0)
    elif input_norm == "standardise":
        sd = spread_floor(x.reshape(len(x), -1).std(0)).reshape(x.shape[1:])
        x = ((x - x.mean(0)) / sd).astype(np.float32)
    y = (y - y.mean(0)) / (y.std(0) + 1e-6)
    dt = np.diff(ts)
    rate = float(1.0 / np.median(dt[dt > 0])) if (dt > 0).any() else 9.0
    if input_norm == "first_minute":
        x = standardise(x, donning_stats(x, rate))
    return Session(path.stem, "openmuscle", x, y.astype(np.float32), rate)


def load_flexgrid_dir(
    directory: str | Path, skipped: list[Skipped] | None = None, input_norm: str = "baseline"
) -> list[Session]:
    """Every usable session in a folder, in file order; the others go to `skipped` with the reason."""
    files = sorted(Path(directory).glob("*.csv"))
    if not files:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"no CSV files in {directory}")
    sessions = []
    for f in files:
        s = load_flexgrid_csv(f, input_norm)
        if isinstance(s, Skipped):
            if skipped is not None:
                skipped.append(s)
        else:
            sessions.append(s)
    if not sessions:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"no usable sessions in {directory}")
    return sessions
