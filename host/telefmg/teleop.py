"""Frames -> streaming model -> (One-Euro) -> retarget -> safety -> sink, with latency accounting:
from the time the frame's bytes were read off the port to the time the command left the sink."""
from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import numpy as np

from .retarget import HandConfig, retarget
from .safety import OneEuro, SafetyConfig, SafetyFilter

__all__ = ["Pipeline", "PipelineLog"]


@dataclass
class PipelineLog:
    t_device_us: list = field(default_factory=list)
    seq: list = field(default_factory=list)
    angles: list = field(default_factory=list)
    commands: list = field(default_factory=list)
    latency_s: list = field(default_factory=list)
    states: list = field(default_factory=list)

    def latency_stats(self) -> dict:
        if not self.latency_s:
            return {}
        ms = np.array(self.latency_s) * 1e3
        return {"n": int(len(ms)), "mean_ms": float(ms.mean()), "p50_ms": float(np.percentile(ms, 50)),
                "p99_ms": float(np.percentile(ms, 99)), "max_ms": float(ms.max())}


class Pipeline:
    def __init__(self, band, runner, hand: HandConfig | None = None, sink=None, safety: SafetyConfig | None = None,
                 smoothing: OneEuro | None = None, keep_log: bool = True) -> None:
        self.band, self.runner, self.hand, self.sink = band, runner, hand, sink
        self.safety = SafetyFilter(hand, safety) if hand is not None else None
        self.smoothing = smoothing
        self.log = PipelineLog()
        self.keep_log = keep_log

    def _emit(self, t_wall: float, angles: np.ndarray | None, seq: int, t_arrival: float | None) -> None:
        q = None
        if self.hand is not None:
            target = retarget(angles, self.hand) if angles is not None else None
            q = self.safety.update(t_wall, target)
        if self.sink is not None:
            kw = {"seq": seq, "state": self.safety.state if self.safety else "live", "angles_deg": angles}
            self.sink.send(q if q is not None else angles, **kw)
        t_sent = time.time()
        if self.keep_log:
            if t_arrival is not None:
                self.log.latency_s.append(t_sent - t_arrival)
            if q is not None:
                self.log.commands.append(q)
                self.log.states.append(self.safety.state)

    def _on_frames(self, part, on_frame=None) -> None:
        with self._lock:
            for i in range(len(part)):
                angles = self.runner.step(part.calibrated[i])
                if self.smoothing is not None:
                    angles = self.smoothing(part.t_host[i], angles)
                self._emit(time.monotonic(), angles, int(part.seq[i]), float(part.t_arrival[i]))
                self._last_frame = time.monotonic()
                if self.keep_log:
                    self.log.t_device_us.append(int(part.t_device_us[i]))
                    self.log.seq.append(int(part.seq[i]))
                    self.log.angles.append(angles)
                if on_frame is not None:
                    on_frame(part, i, angles)
                self._done += 1

    def run(self, duration_s: float | None = None, frames: int | None = None, tick_s: float = 0.02,
            on_frame=None) -> PipelineLog:
        """Processes frames in the device's reader thread as they are decoded (no hand-off); this
        thread only ticks the safety rules when frames stop coming."""
        t_end = None if duration_s is None else time.monotonic() + duration_s
        self._lock = threading.Lock()
        self._done = 0
        self._last_frame = time.monotonic()
        self.band.read_available()  # frames that waited in the buffer are stale: start from now
        listener = lambda part: self._on_frames(part, on_frame)  # noqa: E731
        self.band.add_listener(listener)
        try:
            while (t_end is None or time.monotonic() < t_end) and (frames is None or self._done < frames):
                time.sleep(tick_s)
                with self._lock:
                    if time.monotonic() - self._last_frame > tick_s:
                        self._emit(time.monotonic(), None, -1, None)  # no data: the safety rules decide
        finally:
            self.band.remove_listener(listener)
        return self.log
