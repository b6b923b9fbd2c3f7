"""Sessions for training: recordings (docs/RECORDING.md) -> normalised arrays, chunks and windows."""

from __future__ import annotations

import dataclasses
import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.inference.spread import spread_floor

__all__ = [
    "Session",
    "load_recordings",
    "load_split",
    "Normalizer",
    "data_hash",
    "split_sessions",
    "spread_floor",
    "cut_session",
]


@dataclass
class Session:
    name: str
    user: str
    x: np.ndarray  # (T, rows, cols) calibrated pressure
    y: np.ndarray  # (T, outputs) joint angles, deg
    rate_hz: float = 40.0
    t_s: np.ndarray | None = None  # (T,) device time of each frame, s, where known
    # an imported session's own labels (docs/RECORDING.md): their names and units; () for joint angles
    label_names: tuple[str, ...] = ()
    label_units: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.x)


def load_recordings(paths, label: str = "angles", grid=(4, 7)) -> list[Session]:
    """Every session of every file; `label` = 'angles' (glove) or 'true_angles' (emulator truth). An
    imported session (`telefmg import`) brings its own grid and labels, read whatever `label` says."""
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    from .metric import converted

    out = []
    for p in paths:
        f = open_recording(p)
        try:
            for name in list_sessions(f):
                s = load_session(f, name)  # the schema is read in one place: telefmg.recording.writer
                imported = "values" in s
                key = "values" if imported else label
                if key not in s:
                    continue
                x, y = s["calibrated"], s[key]
                ok = np.isfinite(y).all(1) & np.isfinite(x).all(1)
                # frames before the session's baseline are raw counts, not calibrated: skip them (an
                # imported session's frames are as its import made them, baseline or not)
                applied = (s["flags"] & 0x04) != 0
                keep = ok & (applied | imported)
                if keep.sum() < 100:
                    continue
                first = int(np.argmax(keep))
                x, y = x[first:], y[first:]
                units = tuple(s.get("label_units", ()))
                if imported:  # errors read in deg and cm (metric.py)
                    y, units = converted(np.asarray(y), units)
                out.append(
                    Session(
                        f"{Path(p).stem}/{name}",
                        s["user"].get("name", ""),
                        x.reshape(len(x), *s.get("grid", grid)).astype(np.float32),
                        y.astype(np.float32),
                        s["rate_hz"] or 40.0,
                        np.asarray(s["t_device_us"][first:], np.float64) / 1e6,
                        tuple(s.get("label_names", ())),
                        units,
                    )
                )
        finally:
            f.close()
    if not out:
        raise TeleFMGError(
            ErrorCode.BAD_FILE,
            f"no labelled sessions in {', '.join(map(str, paths))}; "
            "record with a glove (`telefmg record --glove`) or run `telefmg sim-dataset`",
        )
    return out


def split_sessions(sessions: list[Session], n_test: int) -> tuple[list[Session], list[Session]]:
    if n_test >= len(sessions):
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"{len(sessions)} sessions cannot hold out {n_test} for testing")
    return sessions[:-n_test] if n_test else sessions, sessions[-n_test:] if n_test else []


def cut_session(s: Session, share: float) -> tuple[Session, Session]:
    """The session's first `share` of frames and the rest, each under the session's name (no clock)."""

    k = int(len(s) * share)
    head = dataclasses.replace(s, x=s.x[:k], y=s.y[:k], t_s=None)
    return head, dataclasses.replace(s, x=s.x[k:], y=s.y[k:], t_s=None)


@dataclass
class Normalizer:
    x_mean: np.ndarray
    x_std: np.ndarray
    y_mean: np.ndarray
    y_std: np.ndarray

    @classmethod
    def fit(cls, sessions: list[Session]) -> Normalizer:
        x = np.concatenate([s.x.reshape(len(s), -1) for s in sessions])
        y = np.concatenate([s.y for s in sessions])
        return cls(x.mean(0), spread_floor(x.std(0)), np.nanmean(y, 0), np.nanstd(y, 0) + 1e-3)  # NaN: held out

    def as_dict(self) -> dict:
        return {"x_mean": self.x_mean, "x_std": self.x_std, "y_mean": self.y_mean, "y_std": self.y_std}

    @classmethod
    def from_dict(cls, d: dict) -> Normalizer:
        return cls(*(np.asarray(d[k], np.float32) for k in ("x_mean", "x_std", "y_mean", "y_std")))

    def x(self, x: np.ndarray) -> np.ndarray:
        shape = x.shape
        return ((x.reshape(*shape[:-2], -1) - self.x_mean) / self.x_std).reshape(shape).astype(np.float32)

    def y(self, y: np.ndarray) -> np.ndarray:
        return ((y - self.y_mean) / self.y_std).astype(np.float32)

    def y_inverse(self, y: np.ndarray) -> np.ndarray:
        return y * self.y_std + self.y_mean


def data_hash(sessions: list[Session]) -> str:
    h = hashlib.sha256()
    for s in sessions:
        h.update(np.ascontiguousarray(s.x).tobytes())
        h.update(np.ascontiguousarray(s.y).tobytes())
    return h.hexdigest()[:16]


def load_split(
    paths: list[str], test_sessions: int, label: str = "angles"
) -> tuple[list[Session], list[Session], Normalizer]:
    """The recordings at paths, the last test_sessions held out: (train, test, normaliser fitted on train)."""
    train, test = split_sessions(load_recordings(paths, label=label), test_sessions)
    return train, test, Normalizer.fit(train)
