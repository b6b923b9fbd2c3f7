"""Records a band (and optionally a glove) into a RecordingWriter, aligning glove angles to FMG frames."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from telefmg.driver.device import Device
from telefmg.driver.frames import Frames
from telefmg.hand.glove import GloveCalibration, nominal_calibration

from .writer import RecordingWriter

__all__ = ["record_session"]


class _Aligner:
    """Glove angles interpolated at each band frame's host time, once the glove has caught up."""

    def __init__(self) -> None:
        self.g_t = np.zeros(0)
        self.g_a = np.zeros((0, 10), np.float32)
        self.pending_t = np.zeros(0)

    def add_glove(self, t: np.ndarray, angles: np.ndarray) -> None:
        self.g_t = np.concatenate([self.g_t, t])[-4000:]
        self.g_a = np.concatenate([self.g_a, angles])[-4000:]

    def add_band(self, t: np.ndarray) -> None:
        self.pending_t = np.concatenate([self.pending_t, t])

    def ready(self, final: bool = False) -> np.ndarray:
        if len(self.pending_t) == 0 or len(self.g_t) < 2:
            if final and len(self.pending_t):
                out = np.full((len(self.pending_t), 10), np.nan, np.float32)
                self.pending_t = np.zeros(0)
                return out
            return np.zeros((0, 10), np.float32)
        n = len(self.pending_t) if final else int(np.searchsorted(self.pending_t, self.g_t[-1], side="right"))
        t = self.pending_t[:n]
        self.pending_t = self.pending_t[n:]
        out = np.stack([np.interp(t, self.g_t, self.g_a[:, j]) for j in range(10)], 1).astype(np.float32)
        return out


def record_session(
    band: Device,
    writer: RecordingWriter,
    duration_s: float,
    glove: Device | None = None,
    calibration: GloveCalibration | None = None,
    on_tick: Callable[[float], None] | None = None,
    stop: Callable[[], bool] | None = None,
) -> dict[str, Any]:
    """Streams until duration_s (or stop()); the caller has started the devices."""
    cal = calibration or nominal_calibration()
    aligner = _Aligner() if glove is not None else None
    t0 = time.monotonic()
    gaps_written = 0

    def take(frames: Frames, final: bool = False) -> None:
        """Writes band frames and whatever the glove has, then the labels the glove now covers."""
        if len(frames):
            writer.write_frames("band", frames)
            if aligner is not None:
                aligner.add_band(frames.t_host)
        if glove is None or aligner is None:
            return
        g = glove.read_available()
        if len(g):
            angles = cal.apply(g.raw)
            writer.write_frames("glove", g, angles)
            aligner.add_glove(g.t_host, angles)
        labels = aligner.ready(final=final)
        if len(labels):
            writer.write_labels(labels)

    while True:
        elapsed = time.monotonic() - t0
        if elapsed >= duration_s or (stop is not None and stop()):
            break
        frames = band.read(1, timeout=0.2)
        take(type(frames).concat([frames, band.read_available()], band.info.n, band.info.grid_shape))
        for gap in band.stats.gaps[gaps_written:]:
            writer.write_gap(*gap)
            gaps_written += 1
        if on_tick is not None:
            on_tick(elapsed)
    take(band.read_available(), final=True)  # what is already buffered, then close the label stream
    writer.flush()
    return dict(writer.counts)
