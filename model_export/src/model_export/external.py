"""External grid FMG data for the models: a folder of OpenMuscle FlexGrid CSVs (read through `telefmg
import`'s flexgrid preset, telefmg.importing.presets, which handles the traps the data set's README
lists and reports them) or any recording `telefmg import` wrote. Each session's inputs are then
normalised one of four ways: raw counts; minus a per-session baseline (the median of its quietest
10 % of frames); each cell standardised over its session; or standardised by the session's first
minute only (the unsupervised donning adaptation, donning.py: causal after it)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.importing import import_tables, preset
from telefmg.importing.assemble import MIN_ROWS, ImportedSession, quiet_baseline

from .data import Session, spread_floor
from .donning import donning_stats, standardise

__all__ = ["load_flexgrid_csv", "load_flexgrid_dir", "load_external", "Skipped", "MIN_ROWS", "INPUT_NORMS"]

INPUT_NORMS = ("none", "baseline", "standardise", "first_minute")


@dataclass(frozen=True)
class Skipped:
    name: str
    reason: str


def _normalised(name: str, user: str, raw: np.ndarray, grid, y: np.ndarray, rate: float, norm: str) -> Session:
    flat = raw.astype(np.float32)
    x = flat.reshape(len(flat), *grid)
    if norm == "baseline":
        x = x - quiet_baseline(flat).reshape(grid)
    elif norm == "standardise":
        sd = spread_floor(flat.std(0)).reshape(grid)
        x = ((x - x.mean(0)) / sd).astype(np.float32)
    elif norm == "first_minute":
        x = standardise(x, donning_stats(x, rate))
    return Session(name, user, x, y.astype(np.float32), rate)


def _check_norm(input_norm: str) -> None:
    if input_norm not in INPUT_NORMS:
        raise ValueError(f"input_norm {input_norm!r} is not one of {INPUT_NORMS}")


def _from_import(s: ImportedSession, input_norm: str) -> Session:
    return _normalised(s.name, s.user, s.raw, s.grid, s.labels, s.rate_hz or 9.0, input_norm)


def load_flexgrid_dir(
    directory: str | Path, skipped: list[Skipped] | None = None, input_norm: str = "baseline"
) -> list[Session]:
    """Every usable session of a folder of FlexGrid CSVs, in file order; the others go to `skipped`."""
    _check_norm(input_norm)
    fg = preset("flexgrid")
    result = import_tables([Path(directory)], fg.spec, fg)
    if skipped is not None:
        for f in result.findings:
            if f.kind == "skipped":
                skipped.append(Skipped(Path(f.file).stem, f.reason))
    if not result.sessions:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"no usable sessions in {directory}")
    return [_from_import(s, input_norm) for s in result.sessions]


def load_flexgrid_csv(path: str | Path, input_norm: str = "baseline") -> Session | Skipped:
    """One FlexGrid CSV: its session, or why it was skipped."""
    _check_norm(input_norm)
    fg = preset("flexgrid")
    result = import_tables([Path(path)], fg.spec, fg)
    if result.sessions:
        return _from_import(result.sessions[0], input_norm)
    reason = next((f.reason for f in result.findings if f.kind == "skipped"), "unusable")
    return Skipped(Path(path).stem, reason)


def load_external(
    path: str | Path, skipped: list[Skipped] | None = None, input_norm: str = "baseline"
) -> list[Session]:
    """A folder of FlexGrid CSVs, or a recording from `telefmg import` (any grid, its own labels: the
    raw counts it kept, normalised here)."""
    _check_norm(input_norm)
    if Path(path).is_dir():
        return load_flexgrid_dir(path, skipped, input_norm)
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    out = []
    with open_recording(path) as f:
        for name in list_sessions(f):
            s = load_session(f, name)
            if "values" not in s:
                raise TeleFMGError(
                    ErrorCode.BAD_FILE, f"{path}/{name} is not an imported session: give a file from `telefmg import`"
                )
            src = Path(str(s["band_info"].get("source", name)).split(", ")[0]).stem
            out.append(
                _normalised(src, s["user"].get("name", ""), s["raw"], s["grid"], s["values"], s["rate_hz"], input_norm)
            )
    return out
