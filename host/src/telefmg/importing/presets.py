"""Known data sets as presets of `telefmg import`: the spec their files need, and where a set's own
README documents a trap, the one rule that handles it (named in the import's report)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .spec import ImportSpec

__all__ = ["Preset", "PRESETS", "preset"]


@dataclass(frozen=True)
class LabelKind:
    unit: str
    unit_range: float  # what "the labels moved" is measured against


@dataclass(frozen=True)
class Preset:
    name: str
    about: str
    spec: ImportSpec
    # a file's labels -> (labels as imported, their kind); None: the labels are taken as they are
    labels: Callable[[np.ndarray], tuple[np.ndarray, LabelKind]] | None = None
    # a session whose every label's s.d. stays under this share of its kind's range is skipped, not refused
    still_share: float = 0.0


def _flexgrid_labels(y: np.ndarray) -> tuple[np.ndarray, LabelKind]:
    """OpenMuscle's labeller writes raw counts (about 1000..2000) in some sessions and 0..1 with rest
    1.0 and a fist 0.0 in others (its README): the 0..1 ones are turned so that more means more flexed,
    as in the count sessions; --label-scale zscore then puts every session on its own scale."""
    if float(np.nanmax(np.abs(y))) <= 1.5:
        return (1.0 - y).astype(np.float32), LabelKind("0..1 (turned: 1 is a fist)", 1.0)
    return y, LabelKind("labeller counts", 1000.0)


PRESETS = {
    "flexgrid": Preset(
        "flexgrid",
        "OpenMuscle FlexGrid CSVs (timestamp, R<r>C<c> 12-bit counts of a 4x16 grid, label_0..3), about 9 Hz",
        ImportSpec(
            sensors="R*C*",
            labels="label_*",
            grid="auto",
            label_units="z",
            time="timestamp",
            session_by="file",
            user_by="name:openmuscle",
            baseline="quiet",
            label_scale="zscore",
            preset="flexgrid",
        ),
        labels=_flexgrid_labels,
        still_share=0.01,
    ),
}


def preset(name: str) -> Preset:
    if name not in PRESETS:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"--preset {name!r}: known presets are {', '.join(PRESETS)}")
    return PRESETS[name]
