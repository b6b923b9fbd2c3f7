"""The view's first seconds, as `telefmg infer` does them: ask the person to relax, capture a baseline
(the model reads baseline-subtracted pressure), and when the arm moved say why and try again. `state`
is what the page shows: the phase, its text and the seconds left."""

from __future__ import annotations

import threading
import time

from telefmg import TeleFMGError
from telefmg.driver.info import RELAXED_FRAMES

__all__ = ["StartupBaseline"]

LEAD_S = 2.0  # seconds to relax before the capture starts (the countdown is on the page)
TRIES = 5


class StartupBaseline:
    def __init__(self, monitor) -> None:
        self.monitor = monitor
        self.lock = threading.Lock()
        self._state: dict = {"phase": "off"}
        self._ends_at = 0.0
        self._cancel = threading.Event()
        self.thread: threading.Thread | None = None

    def state(self) -> dict:
        with self.lock:
            s = dict(self._state)
        if s["phase"] in ("relax", "capturing", "refused"):
            s["left_s"] = round(max(0.0, self._ends_at - time.monotonic()), 1)
        return s

    def _set(self, phase: str, text: str, seconds: float = 0.0) -> None:
        with self.lock:
            self._state, self._ends_at = {"phase": phase, "text": text}, time.monotonic() + seconds

    def start(self) -> None:
        self.thread = threading.Thread(target=self._run, daemon=True, name="view-baseline")
        self.thread.start()

    def cancel(self) -> None:
        """Another capture supersedes this one (the person pressed the button, or a calibration began)."""
        self._cancel.set()

    def _run(self) -> None:
        rate = self.monitor.band.rate_hz or self.monitor.band.info.rate_default
        phase, text = "relax", "relax your arm, hand loose: the baseline is captured in"
        for attempt in range(1, TRIES + 1):
            self._set(phase, text, LEAD_S)
            if self._cancel.wait(LEAD_S):
                return self._set("off", "")
            self._set("capturing", "keep the arm still: capturing the baseline", RELAXED_FRAMES / rate)
            try:
                base = self.monitor.capture_baseline()
            except TeleFMGError as e:
                if self._cancel.is_set():
                    return self._set("off", "")
                phase = "refused"  # the reason stays on the page through the next lead
                text = f"baseline refused ({e.message}); relax the arm: try {attempt + 1}/{TRIES} in"
                continue
            return self._set("ready", f"baseline {base.id} captured")
        self._set("failed", "no baseline: the arm kept moving; relax it and press 'capture baseline'")
