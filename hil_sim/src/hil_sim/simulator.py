"""The emulator: a band and a glove running the firmware core, in real time or as fast as possible."""

from __future__ import annotations

import select
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .board_shape import BoardShape
from .devices import VirtualDevice
from .endpoints import Endpoint, MemoryEndpoint, PtyEndpoint, TcpEndpoint
from .faults import FaultConfig
from .forearm import Forearm, SessionFit
from .glove import Glove
from .hand_state import Motion
from .hardware import HardwareFaults
from .native import BAND, GLOVE
from .realism import Realism
from .replay import GapDropper, ReplayClock, ReplayMotion, ReplayPhysics, load_replay
from .scenarios import make_scenario
from .users import get_user

__all__ = ["SimConfig", "Simulator"]

REALTIME_SLICE_S = 0.002  # the longest step virtual time takes in real-time mode (a frame at 500 Hz)
IDLE_MIN_S, IDLE_MAX_S = 0.0005, 0.02  # the real-time loop's sleeps: the fine cadence, and the longest idle one
STREAM_SLEEP_MAX_S = 0.25  # the longest sleep until a streaming device's next scan (how soon stop() is seen)
NO_FAULTS = FaultConfig()


@dataclass
class SimConfig:
    user: str = "train"
    seed: int = 0
    scenario: str = "protocol"
    minutes: float = 600.0
    realtime: bool = True
    faults: str = ""
    glove_faults: str = ""
    link: str = "pty"  # pty, tcp, memory
    tcp_port: int = 0
    band: bool = True
    glove: bool = True
    severity: float | None = None  # strength of the non-idealities (realism.py); None: the calibrated one
    effects: dict[str, float] = field(default_factory=dict)  # effect strengths set by name over the severity's
    hw: str = ""  # a hand-built band's wiring faults (hardware.py), e.g. "open:5,stuck_bank:1"
    replay: str = ""  # a recording (.h5) whose counts drive the devices instead of the forearm (replay.py)
    replay_session: str = ""  # which of its sessions (default: the first)
    speed: float = 1.0  # the replay's clock against the emulator's
    loop: bool = False  # the replay starts again at its end
    model: str = ""  # a model blob (.fmgm) in the band's flash, as `make teensy MODEL=` builds it


def _read_model(path: str) -> bytes:
    if not path:
        return b""
    from pathlib import Path

    from telefmg.driver import read_blob

    return read_blob(str(Path(path).expanduser()))


class Simulator:
    def __init__(self, cfg: SimConfig) -> None:
        self.cfg = cfg
        user = get_user(cfg.user)
        rng = np.random.default_rng(cfg.seed)
        self.realism = Realism.at(cfg.severity, **cfg.effects)
        self.fit = SessionFit.random(rng, self.realism)
        band_physics: Forearm | ReplayPhysics
        glove_physics: Glove | ReplayPhysics
        gaps: GapDropper | None = None
        band_board: BoardShape | None = None
        if cfg.replay:
            rec = load_replay(cfg.replay, cfg.replay_session)
            motion = ReplayMotion(rec.band, rec.angles, cfg.speed, cfg.loop)
            self.scenario: Motion = motion
            band_physics = ReplayPhysics(rec.band, motion.clock)
            gaps = GapDropper(rec.band, motion) or None
            glove_physics = (
                Glove(cfg.seed, realism=self.realism)
                if rec.glove is None
                else ReplayPhysics(rec.glove, ReplayClock(rec.glove.length_s, cfg.speed, cfg.loop))
            )
            band_board = rec.board
            if band_board is not None and cfg.hw:
                raise TeleFMGError(
                    ErrorCode.BAD_ARGUMENT,
                    f"sim:// hw= models the 28-sensor band's circuit; this replay is a {band_board.rows}x"
                    f"{band_board.cols} board: leave hw= out",
                )
        else:
            self.scenario = make_scenario(cfg.scenario, cfg.minutes, cfg.seed, user=user)
            band_physics = Forearm(user, self.fit, cfg.seed, realism=self.realism)
            glove_physics = Glove(cfg.seed, realism=self.realism)
        self.devices: dict[str, VirtualDevice] = {}
        if cfg.band:
            self.devices["band"] = VirtualDevice(
                BAND,
                band_physics,
                self.scenario,
                self._endpoint("band", 0),
                FaultConfig.parse(cfg.faults),
                cfg.seed,
                flash_model=_read_model(cfg.model),
                hardware=HardwareFaults.parse(cfg.hw),
                link_filter=gaps.process if gaps is not None else None,
                board=band_board,
            )
        if cfg.glove:
            self.devices["glove"] = VirtualDevice(
                GLOVE,
                glove_physics,
                self.scenario,
                self._endpoint("glove", 1),
                FaultConfig.parse(cfg.glove_faults),
                cfg.seed,
            )
        self._faulted = any(d.faults_cfg != NO_FAULTS for d in self.devices.values())
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.t_s = 0.0
        self.error: BaseException | None = None

    def _endpoint(self, name: str, index: int) -> Endpoint:
        if self.cfg.link == "memory":
            return MemoryEndpoint()
        if self.cfg.link == "tcp":
            return TcpEndpoint(self.cfg.tcp_port + index if self.cfg.tcp_port else 0)
        directory = getattr(self, "_dir", None)
        ep = PtyEndpoint(name, directory)
        self._dir = ep.dir
        return ep

    def port(self, name: str) -> str:
        return str(self.devices[name].endpoint.path)

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def unplugged_for_s(self) -> float | None:
        """Seconds until the last unplugged device is plugged back in; None if none is unplugged."""
        waits = [d.offline_until - d.t_s for d in self.devices.values() if d.offline_until is not None]
        return max(waits) if waits else None

    # ---- driving time ----
    def step(self, t_s: float) -> int:
        """Run every device to virtual time t_s; returns bytes the links still hold back."""
        held = 0
        for d in self.devices.values():
            d.pump(t_s)
            d.run_until(t_s)
            held += d.pump(t_s)
        self.t_s = t_s
        return held

    def run_realtime(self, duration_s: float | None = None) -> None:
        t0 = time.monotonic() - self.t_s
        while not self._stop.is_set():
            now = time.monotonic() - t0
            if duration_s is not None and now >= duration_s:
                break
            # A loaded host can hold this thread back for tens of ms: catching up in one step would
            # hand the link a burst no real band makes (a Bluetooth UART drains as the frames come,
            # so its buffer would overflow and drop frames the band never drops).
            t, held = self.t_s, 0
            fine = self._fine()
            slice_s = REALTIME_SLICE_S if fine else self._plain_slice_s()
            while t < now:  # a wake-up's few µs past the slice go with it, not in a step of their own
                t = now if now - t < 1.1 * slice_s else t + slice_s
                held = self.step(t)
            self._idle(IDLE_MIN_S if fine or held else self._idle_s(now))

    def _fine(self) -> bool:
        """The fine cadence: while a link fault is scheduled or a Bluetooth UART paces the bytes out."""
        return self._faulted or any(d.offline_until is not None for d in self.devices.values())

    def _plain_slice_s(self) -> float:
        """A plain link's step: IDLE_MAX_S of frames at once (1.5 KB at 1 kHz), or one frame when the
        fastest stream is slower (a 40 Hz band then costs one step a frame)."""
        periods = [d.dev.period_us / 1e6 for d in self.devices.values() if d.dev.period_us]
        return max(min(periods, default=IDLE_MAX_S), IDLE_MAX_S)

    def _idle_s(self, now: float) -> float:
        """How long the real-time loop may sleep: until the next scan of any streaming device (a host's
        bytes wake it sooner; at most STREAM_SLEEP_MAX_S), IDLE_MAX_S while none streams."""
        ticks = [d.dev.next_tick_ns / 1e9 - now for d in self.devices.values() if d.dev.period_us]
        if not ticks:
            return IDLE_MAX_S
        return min(max(min(ticks), IDLE_MIN_S), STREAM_SLEEP_MAX_S)

    def _idle(self, seconds: float) -> None:
        fds = [f for d in self.devices.values() for f in d.endpoint.fds()]
        start = time.monotonic()
        if fds and seconds > IDLE_MIN_S:
            select.select(fds, [], [], seconds)
        if time.monotonic() - start < IDLE_MIN_S:  # a host's bytes (or a closed pty) woke it at once
            self._stop.wait(IDLE_MIN_S)

    def run_fast(self, duration_s: float, step_s: float = 0.05) -> None:
        """As fast as possible, never dropping: virtual time waits while a link is backed up. Until a
        device streams it passes in real time: a band waits on its host, and the virtual arm would
        otherwise be minutes into its scenario (moving) when the host asks for a relaxed baseline."""
        t = self.t_s
        while not self._stop.is_set() and t < duration_s:
            if self.step(t) > 0:
                for d in self.devices.values():
                    d.endpoint.wait(0.01)
                continue
            if not any(d.dev.streaming for d in self.devices.values()):
                self._stop.wait(step_s)
            t = min(t + step_s, duration_s)

    def start(self) -> Simulator:
        def target() -> None:
            try:
                if self.cfg.realtime:
                    self.run_realtime()
                else:
                    self.run_fast(self.scenario.duration_s)
            except BaseException as e:  # surfaced to the caller through .error
                self.error = e

        self._thread = threading.Thread(target=target, name="telefmg-sim", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        for d in self.devices.values():
            d.close()
            if isinstance(d.endpoint, TcpEndpoint):
                d.endpoint.shutdown()

    def fault_logs(self) -> dict[str, dict[str, Any]]:
        return {name: d.injector.log.as_dict() for name, d in self.devices.items()}

    def __enter__(self) -> Simulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
