"""Frames -> streaming model -> (One-Euro) -> (pose snapper) -> retarget -> safety -> sink. Latency is counted from the
time the frame's bytes were read off the port to the time the command left the sink."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from telefmg.inference.live import InferenceLog, StreamingInference

from .pose_snap import PoseSnapper
from .retarget import HandConfig, retarget
from .safety import SafetyConfig, SafetyFilter
from .smoothing import OneEuro

__all__ = ["Pipeline", "PipelineLog"]


@dataclass
class PipelineLog(InferenceLog):
    commands: list = field(default_factory=list)  # joint commands sent to the hand
    states: list = field(default_factory=list)  # the safety layer's state at each command


class Pipeline:
    def __init__(
        self,
        band,
        runner,
        hand: HandConfig | None = None,
        sink=None,
        safety: SafetyConfig | None = None,
        smoothing: OneEuro | None = None,
        keep_log: bool = True,
        snapper: PoseSnapper | None = None,
    ) -> None:
        self.band, self.runner, self.hand, self.sink = band, runner, hand, sink
        self.snapper = snapper
        self.safety = SafetyFilter(hand, safety) if hand is not None else None
        self.smoothing = smoothing
        self.keep_log = keep_log
        self.log = PipelineLog()

    def emit(self, angles: np.ndarray | None, seq: int) -> None:
        """One command from these angles (None: none this frame) through retargeting and safety to the sink."""
        q = None
        if self.hand is not None and self.safety is not None:
            target = retarget(angles, self.hand) if angles is not None else None
            q = self.safety.update(time.monotonic(), target)
        if self.sink is not None:
            state = self.safety.state if self.safety else "live"
            out = q if q is not None else angles  # stamp: when the command was made, the same for every sink
            self.sink.send(out, seq=seq, state=state, angles_deg=angles, stamp=time.time())
        if self.keep_log and q is not None and self.safety is not None:
            self.log.commands.append(q)
            self.log.states.append(self.safety.state)

    def run(self, duration_s: float | None = None, frames: int | None = None, on_frame=None) -> PipelineLog:
        """In the device's reader thread as frames are decoded; when frames stop coming, the safety
        rules decide (hold, then ease open)."""

        def handle(part, i, angles):
            if self.smoothing is not None:
                angles[:] = self.smoothing(part.t_host[i], angles)
            if self.snapper is not None and not self.runner.warming_up:
                angles[:] = self.snapper.update(float(part.t_host[i]), angles)
            # before the model has a full history its outputs are not poses: the hand gets none
            self.emit(None if self.runner.warming_up else angles, int(part.seq[i]))
            if on_frame is not None:
                on_frame(part, i, angles)

        stream = StreamingInference(self.band, self.runner, self.keep_log, self.log)
        stream.run(duration_s, frames, on_frame=handle, on_idle=lambda: self.emit(None, -1))
        return self.log

    def on_device_frame(self, on_frame=None):
        """The handler for the band's own ANGLES (frames, i): smoothing, then the command; the first
        frames of a stream rest on zero history, so the hand gets none of them. Latency is counted as for
        the host's model: from the frame's bytes being read to the command leaving the sink."""
        from telefmg.driver import WARMUP_FRAMES

        seen = 0

        def frame(frames, i: int) -> None:
            nonlocal seen
            angles = frames.angles[i]
            if self.smoothing is not None:
                angles = self.smoothing(float(frames.t_host[i]), angles)
            seen += 1
            if self.snapper is not None and seen > WARMUP_FRAMES:
                angles = self.snapper.update(float(frames.t_host[i]), angles)
            self.emit(None if seen <= WARMUP_FRAMES else angles, int(frames.seq[i]))
            if on_frame is not None:
                on_frame(frames, i, angles)
            if self.keep_log:
                self.log.latency_s.append(time.time() - float(frames.t_host[i]))
                self.log.t_device_us.append(int(frames.t_device_us[i]))
                self.log.seq.append(int(frames.seq[i]))
                self.log.angles.append(angles)

        return frame

    def run_on_device(self, *, rate: int | None, baseline_frames: int, max_spread: int, duration: float | None) -> int:
        """The band's own ANGLES instead of a model here (Band.run_angles): frames handed on."""
        return self.band.run_angles(
            self.on_device_frame(),
            rate=rate,
            baseline_frames=baseline_frames,
            max_spread=max_spread,
            duration=duration,
            on_idle=lambda: self.emit(None, -1),
        )

    def wind_down(self, tick_s: float = 0.02) -> None:
        """The stop rule when teleop ends: no more frames, so the hand holds and then eases open, as it does
        when frames stop mid-run; every sink gets these commands last, ending in the open pose."""
        if self.safety is None or self.sink is None:
            return
        cfg = self.safety.cfg
        deadline = time.monotonic() + cfg.ease_after_s + cfg.ease_s + 1.0
        while self.safety.state != "open" and time.monotonic() < deadline:
            self.emit(None, -1)
            time.sleep(tick_s)
