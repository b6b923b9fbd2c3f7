"""Glove-free calibration from the page: `telefmg calibrate`'s timeline (rest, then ten prompted
poses) shown live, the band recorded over it, the fit made by `telefmg calibrate --from` in its own
process (the models layer is never imported here), and the live model swapped for the adapted one."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

from telefmg import TeleFMGError
from telefmg.driver.info import RELAXED_MAX_SPREAD
from telefmg.errors import ErrorCode
from telefmg.hand.poses import PROMPT_BASELINE_S, prompt_steps
from telefmg.inference import ADAPTATIONS, adaptation_of, make_runner
from telefmg.subcommand import run_command

__all__ = ["GuidedCalibration"]

FIT_TIMEOUT_S = 600


class GuidedCalibration:
    """One calibration at a time; `state` is what the page shows (phase, text, seconds left)."""

    def __init__(self, monitor, model_path: str | None) -> None:
        self.monitor, self.model_path = monitor, model_path
        self.lock = threading.Lock()
        self._state: dict = {"phase": "idle"}
        self._ends_at = 0.0
        self.thread: threading.Thread | None = None

    def state(self) -> dict:
        with self.lock:
            s = dict(self._state)
        if s["phase"] in ("rest", "prompt"):
            s["left_s"] = round(max(0.0, self._ends_at - time.monotonic()), 1)
        return s

    def _set(self, ends_at: float = 0.0, **state) -> None:
        with self.lock:
            self._state, self._ends_at = state, ends_at

    def start(self, out: str) -> dict:
        if self.monitor.runner is None or self.model_path is None:
            return {"ok": False, "error": "no model to calibrate: start `telefmg view` with --model (not none)"}
        kind = adaptation_of(self.monitor.runner.meta.get("adaptation"))
        if not kind.calibratable:  # refused before a minute of prompts, not after
            takes = ", ".join(a.name for a in ADAPTATIONS.values() if a.calibratable)
            return {
                "ok": False,
                "error": f"a model that adapts by {kind.name} cannot be calibrated: start `telefmg view` with one "
                f"trained with --adapt {takes} or none (the shipped tcn_demo is one)",
            }
        if not out or out.endswith((".h5", ".onnx", ".pt")):
            return {"ok": False, "error": "name the calibrated model OUT (OUT.step.onnx and OUT.pt are written)"}
        rate = float(self.monitor.runner.meta["sample_rate_hz"])
        if self.monitor.band.rate_hz != int(rate):
            return {"ok": False, "error": f"stream at the model's {rate:g} Hz first (start at {rate:g} Hz)"}
        if self.thread is not None and self.thread.is_alive():
            return {"ok": False, "error": "a calibration is already running"}
        self.thread = threading.Thread(target=self._run, args=(out, rate), daemon=True, name="view-calibrate")
        self.thread.start()
        return {"ok": True, "out": out}

    def _run(self, out: str, rate: float) -> None:
        recording = f"{out}.prompts-{time.strftime('%Y%m%d-%H%M%S')}.h5"  # each calibration's prompts kept
        Path(recording).parent.mkdir(parents=True, exist_ok=True)
        try:
            self._prompts(recording, rate)
            self._set(phase="fitting", text="adapting the model to the prompted poses ...")
            summary = self._fit(recording, out)
            runner = make_runner(summary["step"])
            with self.monitor.lock:
                self.monitor.runner = runner
            fit = summary["calibration"]["prompt_fit_deg"]
            self._set(
                phase="done",
                text=f"calibrated: the prompted poses fit {fit['before']:.1f} deg before, {fit['after']:.1f} after; "
                f"the view now runs {summary['step']} (calibrate again after about 15 minutes)",
                model=summary["step"],
            )
        except TeleFMGError as e:
            self._set(phase="failed", text=str(e))
        except Exception as e:  # this thread's end: the page must not wait on "fitting" forever
            self._set(phase="failed", text=f"calibration failed: {type(e).__name__}: {e}")

    def _prompts(self, recording: str, rate: float) -> None:
        m = self.monitor
        t0 = time.monotonic()
        (rest_text, _, rest_end), *prompts = prompt_steps()
        self._set(t0 + rest_end, phase="rest", text=rest_text)
        started = m.record_start(recording)
        if not started["ok"]:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, started["error"])
        try:
            try:
                m.capture_baseline(int(PROMPT_BASELINE_S * rate), RELAXED_MAX_SPREAD)
            except TeleFMGError as e:
                raise TeleFMGError(
                    ErrorCode.BASELINE_REFUSED,
                    f"the arm moved during the rest prompt ({e.message}); rest the forearm still and calibrate again",
                ) from None
            for k, (text, start, end) in enumerate(prompts, 1):
                _sleep_until(t0 + start)
                self._set(t0 + end, phase="prompt", text=text, index=k, of=len(prompts))
            _sleep_until(t0 + prompts[-1][2])
        finally:
            m.record_stop()

    def _fit(self, recording: str, out: str) -> dict:
        args = ("--from", recording, "--out", out, "--model", str(self.model_path))
        r = run_command("calibrate", *args, provider="model_export", timeout=FIT_TIMEOUT_S)
        lines = r.stdout.strip().splitlines()
        if r.returncode != 0 or not lines:
            why = (r.stderr.strip().splitlines() or ["no output"])[-1]
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT, f"calibration failed: {why} (the prompts are kept in {recording})"
            )
        return json.loads(lines[-1])


def _sleep_until(deadline: float) -> None:
    while (left := deadline - time.monotonic()) > 0:
        time.sleep(min(left, 0.1))
