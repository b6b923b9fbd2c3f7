"""What the page shows, kept by listeners in the device's reader thread: the newest frame, a strip of
recent values, measured rate, counters, the model's angles (the host's model, or with on_device the
band's own ANGLES) and the glove's; commands from the page run here too. Frames are not copied per
frame for the page: it samples the newest at its own rate."""

from __future__ import annotations

import threading
import time
from collections import deque

from telefmg import Device, Frames, TeleFMGError
from telefmg.glove import nominal_calibration
from telefmg.inference import stale_calibration_note
from telefmg.info import RELAXED_FRAMES, RELAXED_MAX_SPREAD
from telefmg.joints import JOINT_NAMES
from telefmg.protocol import ADC_MAX, Flag

from .band_model import BandModel
from .guided import GuidedCalibration
from .recorder import Recording
from .startup import StartupBaseline

__all__ = ["Monitor"]

STRIP_S = 10.0  # seconds of the strip chart
STRIP_HZ = 50.0  # its resolution: one point per 20 ms, whatever the stream rate
SATURATED = ADC_MAX - 15  # counts: a cell drawn as saturated (firmware board.hpp kSaturationThreshold)


class Monitor:
    def __init__(
        self,
        band: Device,
        runner=None,
        glove: Device | None = None,
        model_path: str | None = None,
        max_recording_bytes: int = 1 << 30,
        on_device: bool = False,
    ) -> None:
        self.band, self.runner, self.glove = band, runner, glove
        self.band_model = BandModel(band) if on_device else None
        self.max_recording_bytes = max_recording_bytes
        self.lock = threading.Lock()
        self.capture_lock = threading.Lock()  # one baseline capture at a time: start-up, button, calibration
        self._reset_runner = False  # set by commands; the reader thread resets the model's history
        self.latest: Frames | None = None
        self.strip: deque = deque(maxlen=int(STRIP_S * STRIP_HZ))  # (index, t, calibrated row)
        self._strip_n = 0  # points ever added: a page asks for those after the last it has
        self._last_strip_t = -1e9
        self._arrivals: deque = deque()  # (t, n) of the last second, for the measured rate
        self.angles: list[float] | None = None
        self.warming_up = True
        self.glove_angles: list[float] | None = None
        self.recording: Recording | None = None
        self.baseline_t = time.time()
        self.last_error = ""
        self._cal = nominal_calibration()
        self.guided = GuidedCalibration(self, model_path)  # always from the model given at start: no compounding
        self.startup = StartupBaseline(self)
        band.add_listener(self._on_band)
        if glove is not None:
            glove.add_listener(self._on_glove)

    # ---- in the reader threads: keep them short ----
    def _on_band(self, frames: Frames) -> None:
        angles, runner = None, self.runner  # one runner per batch: a calibration may swap it
        if runner is not None and self._reset_runner:  # here, in the thread that steps it
            self._reset_runner = False
            runner.reset()
        if runner is not None:
            for row in frames.calibrated:  # the model needs every frame; the page only the newest
                angles = runner.step(row)
        now = time.time()
        with self.lock:
            self.latest = frames
            self._arrivals.append((now, len(frames)))
            if now - self._last_strip_t >= 1.0 / STRIP_HZ:
                self._last_strip_t = now
                self.strip.append((self._strip_n, float(frames.t_host[-1]), frames.calibrated[-1].copy()))
                self._strip_n += 1
            if angles is not None:
                self.angles, self.warming_up = [float(a) for a in angles], bool(runner.warming_up)
            rec = self.recording
        if rec is not None:
            rec.put(frames)  # written by the recording's own thread, not here

    def _on_glove(self, frames: Frames) -> None:
        angles = self._cal.apply(frames.raw[-1:])[0]
        with self.lock:
            self.glove_angles = [float(a) for a in angles]

    def start(self, rate: int | None) -> int:
        """Streams at rate: with on_device DATA and the band's ANGLES, at its model's rate when not given."""
        got = self.band_model.start(rate) if self.band_model else self.band.start(rate)
        self._reset_runner = True
        return got

    # ---- for the page ----
    def rate_measured(self) -> float:
        now = time.time()
        with self.lock:
            while self._arrivals and self._arrivals[0][0] < now - 1.0:
                self._arrivals.popleft()
            return float(sum(n for _, n in self._arrivals))

    def snapshot(self, strip_after: int = -1) -> dict:
        """Everything the page draws, as JSON-ready values; the strip chart's points after index
        strip_after only (a page keeps the rest), so an update stays small at any stream rate."""
        b, info, st = self.band, self.band.info, self.band.stats
        newest = self.band_model.take() if self.band_model is not None else None
        with self.lock:
            if newest is not None:
                self.angles, self.warming_up = newest
            f = self.latest
            strip = [p for p in self.strip if p[0] > strip_after]
            angles, warming, glove, rec = self.angles, self.warming_up, self.glove_angles, self.recording
        frame = None
        if f is not None and len(f):
            raw = f.raw[-1]
            frame = {
                "seq": int(f.seq[-1]),
                "raw": raw.tolist(),
                "calibrated": [round(float(x), 1) for x in f.calibrated[-1]],
                "saturated": (raw >= SATURATED).tolist(),
                "baseline_applied": bool(f.flags[-1] & Flag.BASELINE_APPLIED),
            }
        return {
            "t": time.time(),
            "frame": frame,
            "grid": list(info.grid_shape),
            "strip": {
                "last": strip[-1][0] if strip else strip_after,
                "t": [t for _, t, _ in strip],
                "values": [[round(float(x), 1) for x in v] for _, _, v in strip],
            },
            "link": {
                "rate_requested": b.rate_hz or 0,
                "rate_measured": self.rate_measured(),
                "frames": st.frames,
                "frames_lost": st.frames_lost,
                "device_dropped": st.device_dropped,
                "crc_errors": st.crc_errors,
                "reconnects": st.reconnects,
                "connected": b.connected,
            },
            "device": {
                "kind": info.kind,
                "firmware": ".".join(map(str, info.firmware_version)),
                "link": info.link.name.lower(),
                "rate_max": min(info.rate_max, info.rate_link_max),
                "baseline_id": b.baseline.id,
                "baseline_valid": b.baseline.valid,
                "baseline_age_s": round(time.time() - self.baseline_t, 1),
            },
            "joints": list(JOINT_NAMES),
            "angles": angles,
            "warming_up": warming,
            # a model that adapts to each donning: "adapting: 42 s of 60", then "adapted ..."
            "adaptation": getattr(self.runner, "state", None),
            "on_device": self.band_model is not None,
            # re-read each time: a calibration fresh when the page opened goes stale while it is watched
            "model_note": None if self.runner is None else stale_calibration_note(self.runner.meta),
            "glove_angles": glove,
            "rest": self.startup.state(),
            "recording": None if rec is None else {"path": rec.path, "frames": rec.frames, "note": rec.stopped_why},
            "error": self.last_error,
            "calibration": self.guided.state(),
        }

    # ---- commands from the page (a worker thread runs them; they wait for the device) ----
    def command(self, cmd: dict) -> dict:
        try:
            return self._command(cmd)
        except TeleFMGError as e:
            self.last_error = str(e)
            return {"ok": False, "error": str(e)}

    def _command(self, cmd: dict) -> dict:
        """A command validated by access.validate_command: known action, typed fields, paths in the data folder."""
        action = cmd["action"]
        if action == "start":
            rate = self.start(cmd.get("rate") or (None if self.band_model else self.band.info.rate_default))
            return {"ok": True, "rate": rate}
        if action == "stop":
            self.band.stop()
            return {"ok": True}
        if action == "baseline":
            self.startup.cancel()
            base = self.capture_baseline()
            self.last_error = ""
            return {"ok": True, "id": base.id}
        if action == "record_start":
            return self.record_start(cmd["path"])
        if action == "record_stop":
            return self.record_stop()
        if action == "calibrate":
            self.startup.cancel()  # the calibration captures its own baseline in its rest
            return self.guided.start(cmd["out"])
        raise AssertionError(f"unvalidated action {action!r}")

    def capture_baseline(self, frames: int = RELAXED_FRAMES, max_spread: int = RELAXED_MAX_SPREAD):
        with self.capture_lock:
            base = self.band.capture_baseline(frames, max_spread)
        self.baseline_t = time.time()
        self._reset_runner = True  # the model's history was read against the old baseline (or none)
        return base

    def record_start(self, path: str) -> dict:
        if self.recording is not None:
            return {"ok": False, "error": f"already recording to {self.recording.path}"}
        rec = Recording(path, self.band, self.max_recording_bytes)
        with self.lock:
            self.recording = rec
        return {"ok": True, "path": path}

    def record_stop(self) -> dict:
        with self.lock:
            rec, self.recording = self.recording, None
        return {"ok": False, "error": "not recording"} if rec is None else rec.close()

    def close(self) -> None:
        if self.recording is not None:
            self.record_stop()
