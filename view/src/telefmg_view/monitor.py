"""What the page shows, kept by listeners in the device's reader thread: the newest frame, a strip of
recent values, measured rate, counters, the model's angles (the host's model, or with on_device the
band's own ANGLES) and the glove's; commands from the page run here too. Frames are not copied per
frame for the page: it samples the newest at its own rate."""

from __future__ import annotations

import threading
import time
from collections import deque

from telefmg import Band, Device, Frames, TeleFMGError
from telefmg.driver.info import RELAXED_FRAMES, RELAXED_MAX_SPREAD
from telefmg.hand.glove import nominal_calibration
from telefmg.hand.joints import JOINT_NAMES
from telefmg.inference import stale_calibration_note

from .band_model import BandModel
from .guided import GuidedCalibration
from .history import LinkHistory, strip_picks, strip_tracking
from .recorder import Recording
from .snapshot import SelftestWatch, device_json, frame_json, link_json
from .startup import StartupBaseline

__all__ = ["Monitor"]


def _rounded(angles: list[float] | None) -> list[float] | None:
    return None if angles is None else [round(a, 1) for a in angles]


STRIP_S = 10.0  # seconds of the strip chart
STRIP_HZ = 50.0  # its resolution: one point per 20 ms, whatever the stream rate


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
        self.band, self.runner, self.glove, self.selftest = band, runner, glove, SelftestWatch(band.port_url)
        self.band_model = BandModel(band) if on_device and isinstance(band, Band) else None
        self.max_recording_bytes = max_recording_bytes
        self.lock = threading.Lock()
        self.capture_lock = threading.Lock()  # one baseline capture at a time: start-up, button, calibration
        self._reset_runner = False  # set by commands; the reader thread resets the model's history
        self.latest: Frames | None = None
        # (index, t, calibrated row, predicted angles, glove angles): the strip chart and the angle plots
        self.strip: deque = deque(maxlen=int(STRIP_S * STRIP_HZ))  # at most: a slower stream keeps more
        self._strip_n = 0  # points ever added: a page asks for those after the last it has
        self._last_strip_t = -1e9
        self._arrivals: deque = deque()  # (t, n) of the last second, for the measured rate
        self.angles: list[float] | None = None
        self.warming_up = True
        self.glove_angles: list[float] | None = None
        self.recording: Recording | None = None
        self.recordings: list[dict] = []  # those made in this run, for the page's list and downloads
        self.link_history = LinkHistory()
        self._tracking: tuple[float, dict] = (0.0, {"mae": None, "lag_ms": None})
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
        picks, self._last_strip_t = strip_picks(frames.t_host, self._last_strip_t, STRIP_HZ)
        picked = {}  # the model's angles at the frames that become points of the 10 s plots
        if runner is not None:
            for i, row in enumerate(frames.calibrated):  # the model needs every frame; the page only some
                angles = runner.step(row)
                if i in picks:
                    picked[i] = [float(a) for a in angles]
        now = time.time()
        with self.lock:
            self.latest = frames
            self._arrivals.append((now, len(frames)))
            if angles is not None:
                self.angles, self.warming_up = [float(a) for a in angles], bool(runner.warming_up)
            for i in picks:
                point = (self._strip_n, float(frames.t_host[i]), frames.calibrated[i].copy())
                self.strip.append((*point, picked.get(i, self.angles), self.glove_angles))
                self._strip_n += 1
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

    def tick(self) -> None:
        """Each display tick, with or without a page watching: the link's history keeps its points."""
        st = self.band.stats
        self.link_history.sample(time.time(), self.rate_measured(), st.frames_lost, st.device_dropped, st.reconnects)

    def tracking(self) -> dict:
        """The prediction against the glove over the strip's 10 s, made again at most twice a second."""
        now = time.time()
        if now - self._tracking[0] >= 0.5:
            with self.lock:
                points = [(p[1], p[3], p[4]) for p in self.strip]
            self._tracking = (now, strip_tracking(points, STRIP_S))
        return self._tracking[1]

    def snapshot(self, strip_after: int = -1, link_after: int = -1) -> dict:
        """Everything the page draws, as JSON-ready values; the strip's points after index strip_after
        and the link history's after link_after only (a page keeps the rest), so an update stays small
        at any stream rate."""
        b, info = self.band, self.band.info
        newest = self.band_model.take() if self.band_model is not None else None
        with self.lock:
            if newest is not None:
                self.angles, self.warming_up = newest
            f = self.latest
            strip = [p for p in self.strip if p[0] > strip_after]
            angles, warming, glove, rec = self.angles, self.warming_up, self.glove_angles, self.recording
        return {
            "t": time.time(),
            "frame": None if f is None or not len(f) else frame_json(f),
            "grid": list(info.grid_shape),
            "strip": {
                "last": strip[-1][0] if strip else strip_after,
                "t": [p[1] for p in strip],
                "values": [[round(float(x), 1) for x in p[2]] for p in strip],
                "angles": [_rounded(p[3]) for p in strip],
                "glove": [_rounded(p[4]) for p in strip],
            },
            "tracking": self.tracking(),
            "link_history": self.link_history.after(link_after),
            "recordings": list(self.recordings),
            "link": link_json(b, self.rate_measured()),
            "device": device_json(b, self.baseline_t),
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
            "selftest": self.selftest.get(),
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
        if rec is None:
            return {"ok": False, "error": "not recording"}
        summary = rec.close()
        self.recordings = [r for r in self.recordings if r["name"] != summary["name"]] + [summary]  # made again
        return summary

    def close(self) -> None:
        if self.recording is not None:
            self.record_stop()
