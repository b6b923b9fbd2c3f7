"""Streaming inference on a device: every decoded frame goes through the model in the reader thread
(no hand-off), and the latency from the frame's bytes being read to its result being handed on is
logged."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telefmg.driver.device import Device
from telefmg.driver.frames import Frames

from .runners import Runner

__all__ = ["InferenceLog", "StreamingInference", "latency_stats"]

# Called for each frame with (frames, index, angles); its own work counts in the latency.
OnFrame = Callable[[Frames, int, np.ndarray], None]


def latency_stats(latency_s: list[float]) -> dict[str, Any]:
    if not latency_s:
        return {}
    ms = np.array(latency_s) * 1e3
    return {
        "n": int(len(ms)),
        "mean_ms": float(ms.mean()),
        "p50_ms": float(np.percentile(ms, 50)),
        "p99_ms": float(np.percentile(ms, 99)),
        "max_ms": float(ms.max()),
    }


@dataclass
class InferenceLog:
    t_device_us: list[Any] = field(default_factory=list)
    seq: list[Any] = field(default_factory=list)
    angles: list[Any] = field(default_factory=list)
    latency_s: list[Any] = field(default_factory=list)

    def latency_stats(self) -> dict[str, Any]:
        return latency_stats(self.latency_s)


class StreamingInference:
    def __init__(self, device: Device, runner: Runner, keep_log: bool = True, log: InferenceLog | None = None) -> None:
        self.device, self.runner, self.keep_log = device, runner, keep_log
        self.log = log if log is not None else InferenceLog()
        self.lock = threading.Lock()  # held while a frame is processed; on_idle runs under it too
        self.done = 0
        self.limit: int | None = None  # frames to process in this run; the reader hands them in batches
        self.last_frame = time.monotonic()

    def _on_frames(self, part: Frames, on_frame: OnFrame | None) -> None:
        with self.lock:
            for i in range(len(part)):
                if self.limit is not None and self.done >= self.limit:
                    return  # a batch can hold more frames than were asked for
                angles = self.runner.step(part.calibrated[i])
                if on_frame is not None:
                    on_frame(part, i, angles)
                self.last_frame = time.monotonic()
                if self.keep_log:
                    self.log.latency_s.append(time.time() - float(part.t_arrival[i]))
                    self.log.t_device_us.append(int(part.t_device_us[i]))
                    self.log.seq.append(int(part.seq[i]))
                    self.log.angles.append(angles)
                self.done += 1

    def run(
        self,
        duration_s: float | None = None,
        frames: int | None = None,
        on_frame: OnFrame | None = None,
        on_idle: Callable[[], None] | None = None,
        tick_s: float = 0.02,
    ) -> InferenceLog:
        """Until duration_s or `frames` frames; this thread only calls on_idle (under the lock) each
        tick once frames are overdue (2.5 frame periods past the reader's batching without one: a
        healthy stream never is), and raises what stopped the device's reader."""
        rate = self.device.rate_hz or self.device.info.rate_default
        overdue_s = max(tick_s, 2.5 / rate + self.device.batching_s)
        t_end = None if duration_s is None else time.monotonic() + duration_s
        self.done, self.limit = 0, frames
        self.last_frame = time.monotonic()
        self.device.read_available()  # frames that waited in the buffer are stale: start from now

        def listener(part: Frames) -> None:
            self._on_frames(part, on_frame)

        self.device.add_listener(listener)
        try:
            while (t_end is None or time.monotonic() < t_end) and (frames is None or self.done < frames):
                time.sleep(tick_s)
                self.device.raise_if_failed()
                with self.lock:
                    if on_idle is not None and time.monotonic() - self.last_frame > overdue_s:
                        on_idle()
                self.device.read_available()  # listeners took them; keep the buffer from filling
        finally:
            self.device.remove_listener(listener)
        return self.log
