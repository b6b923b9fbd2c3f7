"""`telefmg selftest`'s run on a band: DIAG (the passive part), then the prompts over a stream."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from telefmg.driver import Band, Frames

from .findings import Guided, Passive, Report
from .timeline import Step, guided_seconds, guided_steps
from .verdicts import judge

__all__ = ["run_selftest", "SELFTEST_RATE_HZ"]

SELFTEST_RATE_HZ = 40


def run_selftest(
    band: Band, press: bool = False, guided: bool = True, show: Callable[[str], None] = print, reads: int = 32
) -> Report:
    sensors = [(s.bank, s.input) for s in band.info.sensors]
    show("passive part: the band reads its inputs (keep the forearm still)")
    t0 = time.monotonic()
    passive = Passive.of(band.diagnose(reads))
    passive_s = time.monotonic() - t0
    stream = None
    if guided:
        steps = guided_steps(press)
        stream = Guided(*_stream(band, steps, show), steps)
    report = judge(passive, stream, sensors)
    report.passive_s = passive_s
    report.guided_s = guided_seconds(press) if guided else 0.0
    return report


def _stream(band: Band, steps: list[Step], show: Callable[[str], None]) -> tuple[np.ndarray, np.ndarray]:
    """Streams for the guided steps, showing each prompt as the band's time reaches it; (t, raw)."""
    rate = band.start(SELFTEST_RATE_HZ)
    parts: list[Frames] = []
    seq0: int | None = None
    shown = 0
    end = steps[-1].end_s
    deadline = time.monotonic() + end * 3 + 10  # a stalled link ends the run rather than hanging it
    try:
        while time.monotonic() < deadline:
            f = band.read(max(1, rate // 10), timeout=1.0)
            if len(f) == 0:
                continue
            parts.append(f)
            if seq0 is None:
                seq0 = int(f.seq[0])
            t_now = (int(f.seq[-1]) - seq0) / rate
            while shown < len(steps) and steps[shown].start_s <= t_now:
                show(steps[shown].text)
                shown += 1
            if t_now >= end:
                break
    finally:
        band.stop()
    frames = Frames.concat(parts, band.info.n) if parts else Frames.empty(band.info.n)
    t = (frames.seq.astype(np.int64) - (seq0 or 0)) / rate
    return t, frames.raw.astype(np.int64)
