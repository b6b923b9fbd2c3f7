"""Tables -> sessions, with the known traps of other tools' data reported, never silently fixed:
- rows without labels or without sensor values are left out, counted, and their first rows named;
- a duplicated file (the same bytes) is imported once, the copy named;
- a clock that runs backwards ends the session: the rows after it are a session of their own;
- a dead channel (one value all session) is named and kept (a model reads it as dead);
- units that change between files (a label's size differs tenfold) are named, with what was done;
- a session under MIN_ROWS labelled rows, a blank grid or a grid with one live row is skipped, named.
Refused, as one coded line naming the file, the row and the fix: a missing column, text in a used
column, a label column that never moves, two rates in one session, a time that is not a number."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .pieces import Piece, check_rate, clock, pieces, rate_of, split_resets, table_files
from .presets import Preset
from .spec import ImportSpec, grid_of, select_columns
from .table import bad_import, read_table

__all__ = ["ImportedSession", "Finding", "Imported", "import_tables", "quiet_baseline", "MIN_ROWS"]

MIN_ROWS = 50
# a grid of 16 cells or more with under 4 non-zero cells in half its frames is blank (a smaller band's
# silent sensors are named one by one as dead channels)
BLANK_GRID, BLANK_CELLS, BLANK_SHARE = 16, 4, 0.5
UNIT_RATIO = 10.0  # a label ten times bigger in one file than in another changed units


@dataclass
class ImportedSession:
    name: str
    user: str
    source: str  # the file (or files, for --session-by folder)
    rows: np.ndarray  # (T,) the file rows kept
    t_s: np.ndarray  # (T,) s from the session's first kept row's clock
    raw: np.ndarray  # (T, cells) float32, the grid's row-major order
    calibrated: np.ndarray  # raw minus the baseline (raw without one)
    baseline: np.ndarray | None  # (cells,) what was subtracted
    grid: tuple[int, int]
    sensor_names: list[str]
    labels: np.ndarray  # (T, K) float32
    label_names: list[str]
    label_units: list[str]
    rate_hz: float
    dead: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Finding:
    kind: str  # unlabelled_rows, missing_values, duplicate_file, clock_reset, dead_channel, units_change, skipped
    file: str
    message: str
    reason: str = ""  # a skipped session's reason alone


@dataclass
class Imported:
    sessions: list[ImportedSession]
    findings: list[Finding]


def quiet_baseline(flat: np.ndarray) -> np.ndarray:
    """A session's relaxed reading without a capture: the median of its quietest 10 % of frames (those
    that change least from the frame before), per channel."""
    activity = np.abs(np.diff(flat, axis=0, prepend=flat[:1])).sum(1)
    quiet = activity <= np.quantile(activity, 0.1)
    out: np.ndarray = np.median(flat[quiet], axis=0)
    return out


def _count(mask: np.ndarray, what: str) -> str:
    n = int(mask.sum())
    return f"{n} {what}" + ("" if n == 1 else "s")


def _rows_named(rows: np.ndarray) -> str:
    shown = ", ".join(str(int(r)) for r in rows[:5])
    return shown + (f" and {len(rows) - 5} more" if len(rows) > 5 else "")


class _Builder:
    def __init__(self, spec: ImportSpec, preset: Preset | None) -> None:
        self.spec, self.preset = spec, preset
        self.findings: list[Finding] = []
        self.sizes: dict[str, dict[str, float]] = {}  # label -> file -> its size before scaling
        self.kinds: dict[str, str] = {}  # file -> the preset's label kind

    def note(self, kind: str, path: Path | str, message: str, reason: str = "") -> None:
        self.findings.append(Finding(kind, str(path), message, reason))

    def session(
        self, piece: Piece, sensors: list[str], grid: tuple[int, int], labels: list[str]
    ) -> ImportedSession | None:
        tb, spec = piece.table, self.spec
        index = piece.index
        x_all = np.stack([tb.column(s)[index] for s in sensors], 1)
        y_all = np.stack([tb.column(c)[index] for c in labels], 1)
        no_x = np.isnan(x_all).any(1)
        if no_x.any():
            self.note(
                "missing_values",
                tb.path,
                f"{_count(no_x, 'row')} with an empty sensor cell left out (rows {_rows_named(tb.rows[index[no_x]])})",
            )
        no_y = np.isnan(y_all).any(1) & ~no_x
        if no_y.any():
            self.note(
                "unlabelled_rows",
                tb.path,
                f"{_count(no_y, 'row')} without labels left out (rows {_rows_named(tb.rows[index[no_y]])})",
            )
        keep = ~(no_x | no_y)
        if spec.time:  # on every frame of the session, as the device's clock ran
            check_rate(tb.path, tb.rows[index], clock(tb, spec, index))
        index, rows = index[keep], tb.rows[index[keep]]
        t = clock(tb, spec, index) if len(index) else np.zeros(0)
        flat = x_all[keep].astype(np.float32)
        y = y_all[keep].astype(np.float32)
        name = piece.name
        if len(y) < MIN_ROWS:
            self.skip(tb.path, name, f"under {MIN_ROWS} labelled rows")
            return None
        kind = None
        if self.preset is not None and self.preset.labels is not None:
            y, kind = self.preset.labels(y)
            self.kinds[str(tb.path)] = kind.unit
            if float(y.std(0).max()) < self.preset.still_share * kind.unit_range:
                self.skip(tb.path, name, f"labels never move (sd {y.std(0).max():.3g} in {kind.unit})")
                return None
        for k, c in enumerate(labels):
            if float(np.ptp(y[:, k])) == 0.0:
                raise bad_import(
                    tb.path,
                    int(rows[0]),
                    f"label column {c!r} never moves (always {y[0, k]:g})",
                    "leave it out of --labels, or check the labeller",
                )
        live = (flat != 0).sum(1)
        if flat.shape[1] >= BLANK_GRID and float(np.mean(live < BLANK_CELLS)) > BLANK_SHARE:
            self.skip(tb.path, name, f"blank grid (under {BLANK_CELLS} non-zero cells in most frames)")
            return None
        if grid[0] > 1 and float(np.median(live)) <= grid[1]:
            self.skip(tb.path, name, f"only one row of the {grid[0]}x{grid[1]} grid live")
            return None
        rate = rate_of(t) if spec.time else spec.rate_hz  # of the frames kept, as the models see them
        for k, c in enumerate(labels):
            self.sizes.setdefault(c, {})[str(tb.path)] = float(np.percentile(np.abs(y_all[keep][:, k]), 99))
        dead = [s for k, s in enumerate(sensors) if float(np.ptp(flat[:, k])) == 0.0]
        if dead:
            self.note(
                "dead_channel",
                tb.path,
                f"{len(dead)} sensor(s) read one value all session: {', '.join(dead)} (kept, marked dead)",
            )
        notes = [f"labels: {kind.unit}" if kind else ""]
        return ImportedSession(
            name,
            piece.user,
            str(tb.path),
            rows,
            t - t[0],
            flat,
            flat,
            None,
            grid,
            sensors,
            y.astype(np.float32),
            labels,
            spec.units_for(len(labels)),
            rate if rate > 0 else 0.0,
            dead,
            [n for n in notes if n],
        )

    def finish(self, s: ImportedSession) -> ImportedSession:
        """What is done to a whole session's values: its quiet baseline taken off, its labels z-scored."""
        if self.spec.baseline == "quiet":
            s.baseline = quiet_baseline(s.raw)
            x = s.raw.reshape(len(s.raw), *s.grid)
            s.calibrated = (x - s.baseline.reshape(s.grid)).reshape(len(s.raw), -1).astype(np.float32)
        if self.spec.label_scale == "zscore":
            y = s.labels
            s.labels = ((y - y.mean(0)) / (y.std(0) + 1e-6)).astype(np.float32)
            s.label_units = ["z"] * len(s.label_names)
        return s

    def skip(self, path: Path, name: str, reason: str) -> None:
        self.note("skipped", path, f"session {name} skipped: {reason}", reason)

    def unit_changes(self) -> None:
        for label, per_file in self.sizes.items():
            sized = {f: s for f, s in per_file.items() if s > 0}
            if len(sized) < 2:
                continue
            small, big = min(sized, key=sized.__getitem__), max(sized, key=sized.__getitem__)
            if sized[big] < UNIT_RATIO * sized[small]:
                continue
            if self.preset is not None and self.preset.labels is not None:
                done = f"the {self.preset.name} preset reads each file's kind ({self.kinds[small]}; {self.kinds[big]})"
                done += " and z-scores every session" if self.spec.label_scale == "zscore" else ""
            elif self.spec.label_scale == "zscore":
                done = "every session is z-scored on its own, so their sizes are not compared"
            else:
                done = "not changed: convert them to one unit, or give --label-scale zscore"
            self.note(
                "units_change",
                big,
                f"label {label} reaches {sized[small]:.3g} in {Path(small).name} but {sized[big]:.3g} here: "
                f"its unit changes between files; {done}",
            )
            return  # one line says it; the other labels follow the same files


def import_tables(paths: list[Path], spec: ImportSpec, preset: Preset | None = None) -> Imported:
    spec = spec.checked()
    build = _Builder(spec, preset)
    digests: dict[str, Path] = {}
    grouped: dict[str, list[tuple[Piece, list[str], tuple[int, int], list[str]]]] = {}
    shape: tuple[tuple[int, int], list[str]] | None = None
    for path in table_files(paths):
        table = read_table(path)
        if table.digest in digests:
            build.note(
                "duplicate_file", path, f"the same bytes as {digests[table.digest]}: imported once, this copy left out"
            )
            continue
        digests[table.digest] = path
        sensors = select_columns(table, spec.sensors, "sensor", "--sensors")
        labels = select_columns(table, spec.labels, "label", "--labels")
        both = set(sensors) & set(labels)
        if both:
            raise bad_import(
                path, 1, f"column(s) {sorted(both)} are both sensors and labels", "fix --sensors or --labels"
            )
        grid, ordered = grid_of(spec, sensors, path)
        if shape is not None and (shape[0] != grid or shape[1] != labels):
            raise bad_import(
                path,
                1,
                f"a {grid[0]}x{grid[1]} grid with labels {labels}, unlike the files before it {shape}",
                "import files of one shape together",
            )
        shape = (grid, labels)
        for piece in pieces(table, spec):
            for part, run in enumerate(split_resets(clock(table, spec, piece.index))):
                sub = Piece(
                    table, piece.index[run], piece.name if part == 0 else f"{piece.name}#{part + 1}", piece.user
                )
                if part:
                    build.note(
                        "clock_reset",
                        path,
                        f"the clock goes back at row {int(table.rows[sub.index[0]])}: "
                        f"the rows from there are session {sub.name}",
                    )
                grouped.setdefault(f"{sub.user}\0{sub.name}", []).append((sub, ordered, grid, labels))
    sessions = []
    for parts in grouped.values():
        piece, ordered, grid, labels = parts[0]
        if len(parts) > 1:  # --session-by folder: the folder's files one after another
            built = [build.session(p, o, g, lab) for p, o, g, lab in parts]
            sessions += [build.finish(s) for s in _joined([s for s in built if s is not None])]
            continue
        s = build.session(piece, ordered, grid, labels)
        if s is not None:
            sessions.append(build.finish(s))
    build.unit_changes()
    return Imported(sessions, build.findings)


def _joined(parts: list[ImportedSession]) -> list[ImportedSession]:
    if not parts:
        return []
    first = parts[0]
    offsets = np.cumsum([0.0] + [float(p.t_s[-1]) + 1.0 / max(p.rate_hz, 1e-9) for p in parts[:-1]])
    first.source = ", ".join(p.source for p in parts)
    first.rows = np.concatenate([p.rows for p in parts])
    first.t_s = np.concatenate([p.t_s + o for p, o in zip(parts, offsets)])
    for attr in ("raw", "labels"):
        setattr(first, attr, np.concatenate([getattr(p, attr) for p in parts]))
    first.calibrated = first.raw
    first.dead = sorted(set.intersection(*(set(p.dead) for p in parts)))
    return [first]
