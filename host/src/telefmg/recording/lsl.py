"""LSL outlet with channel metadata (optional: pip install pylsl)."""

from __future__ import annotations

import time
from typing import Any

from telefmg.driver.frames import Frames
from telefmg.driver.info import DeviceInfo
from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["make_outlet", "FrameOutlet"]


class FrameOutlet:
    """Pushes calibrated frames stamped in LSL's clock (pylsl.local_clock, not the epoch), so LSL
    recorders line them up with every other stream."""

    def __init__(self, outlet: Any, pylsl: Any) -> None:
        self.outlet, self._clock = outlet, pylsl.local_clock

    def push(self, frames: Frames) -> None:
        offset = self._clock() - time.time()  # epoch -> LSL clock, read now for each chunk
        self.outlet.push_chunk(frames.calibrated.tolist(), (frames.t_host + offset).tolist())


def make_outlet(info: DeviceInfo, rate_hz: float, name: str = "TeleFMG", kind: str = "FMG") -> FrameOutlet:
    try:
        import pylsl
    except ImportError:
        raise TeleFMGError(ErrorCode.MISSING_EXTRA, "--lsl needs pylsl: pip install 'telefmg[lsl]'") from None
    n = info.n
    si = pylsl.StreamInfo(name, kind, n, rate_hz, "float32", f"telefmg-{info.kind}")
    chans = si.desc().append_child("channels")
    for i, s in enumerate(info.sensors):
        ch = chans.append_child("channel")
        ch.append_child_value("label", f"ch{i}_r{s.row}c{s.col}")
        ch.append_child_value("unit", "adc_counts_minus_baseline")
        ch.append_child_value("bank", str(s.bank))
        ch.append_child_value("input", str(s.input))
    si.desc().append_child_value("grid", f"{info.grid_rows}x{info.grid_cols}")
    return FrameOutlet(pylsl.StreamOutlet(si), pylsl)
