"""A virtual band or glove: firmware core (native port) + physics + fault-injected link."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import FrameSplitter, FrameStatus, MsgType

from .board_shape import BoardShape
from .endpoints import Endpoint
from .faults import BT_BYTES_PER_S, FaultConfig, FaultInjector
from .forearm import Forearm
from .glove import Glove
from .hand_state import Motion
from .hardware import HardwareFaults, HardwareState
from .native import NativeDevice
from .replay import ReplayPhysics

__all__ = ["VirtualDevice", "BT_TX_SPACE"]

USB_BYTES_PER_S = 1_000_000
# The Teensy port's Serial1 transmit buffer (firmware/ports/teensy41/pins.hpp: the core's 64 bytes plus
# 448 added) as availableForWrite() reports it: total - 1. tests/firmware checks both against the core.
BT_TX_SPACE = 64 + 448 - 1
BT_UART_FIFO_BYTES = 4  # the i.MX RT LPUART's transmit FIFO: the UART cannot burst beyond its rate
CHUNK_TICKS = 64


class VirtualDevice:
    def __init__(
        self,
        kind: int,
        physics: Forearm | Glove | ReplayPhysics,
        scenario: Motion,
        endpoint: Endpoint,
        faults: FaultConfig,
        seed: int = 0,
        tx_capacity: int = 4096,
        flash_model: bytes = b"",
        hardware: HardwareFaults | None = None,
        link_filter: Callable[[bytes, float], bytes] | None = None,
        board: BoardShape | None = None,
    ) -> None:
        self.kind, self.physics, self.scenario, self.endpoint = kind, physics, scenario, endpoint
        self.board = board  # a band of another shape (a replay's); None: the band's or glove's own
        self.link_filter = link_filter  # what the device's bytes go through first (a replay's gaps)
        self.flash_model = flash_model  # a model blob "in flash": survives a power cycle, like the firmware
        self.faults_cfg = faults
        self.injector = FaultInjector(faults, seed + kind)
        self.tx_capacity = tx_capacity
        self.hardware = HardwareState(hardware or HardwareFaults(), seed)
        self._rx_frames = FrameSplitter()  # the host's frames while stopped (a DIAG may come in pieces)
        self.dev = self._boot(b"")
        # what starts its clock at the first streamed scan: a person who follows prompts, a replay
        self._begins = [b for b in (getattr(scenario, "begin", None), getattr(physics, "begin", None)) if b]
        self._cache_t = np.zeros(0)
        self._cache_v = self._cache_tau = np.zeros((0, self.dev.n_channels))
        self._ci = 0
        self._held = bytearray()  # device bytes taken from the core but not yet accepted by the link
        self._budget = 0.0
        self._last_t = 0.0
        self.offline_until: float | None = None
        self.reboots = 0
        self._stalling = False
        self._noreads_seen: set[int] = set()

    def _boot(self, storage: bytes) -> NativeDevice:
        dev = NativeDevice(self.kind, storage, self.board)
        if self.flash_model:
            refused = dev.use_flash_model(self.flash_model)
            if refused:
                from telefmg.driver.naks import model_nak_reason

                raise TeleFMGError(
                    ErrorCode.BAD_ARGUMENT,
                    f"sim:// model refused by the band: {model_nak_reason(refused >> 24, refused & 0xFFFFFF)}",
                )
        hw = self.hardware.faults
        if hw:
            dev.set_circuit_faults(hw.stuck_bank, hw.read_noise_v(), self.hardware.seed + 1)
        dev.set_tx_capacity(BT_TX_SPACE if self.faults_cfg.throttle_bt else self.tx_capacity)
        if self.faults_cfg.throttle_bt:
            dev.set_link(2, BT_BYTES_PER_S)
        else:
            dev.set_link(1, USB_BYTES_PER_S)
        return dev

    @property
    def t_s(self) -> float:
        return self.dev.now_ns / 1e9

    # ---- physics ----
    def _refill(self, t0: float, period_s: float) -> None:
        t = t0 + period_s * np.arange(CHUNK_TICKS)
        h = self.scenario.sample(t)
        v, tau = self.physics.sensor_volts(h)
        v, tau = self.hardware.apply(v, tau, t)
        self._cache_t, self._cache_v, self._cache_tau, self._ci = t.astype(np.float64), v, tau, 0

    def _sensors_at(self, t: float, period_s: float) -> None:
        if self._ci >= len(self._cache_t) or abs(self._cache_t[self._ci] - t) > period_s / 2:
            self._refill(t, period_s)
        self.dev.set_sensors(self._cache_v[self._ci], self._cache_tau[self._ci])
        self._ci += 1

    def run_until(self, t_end: float) -> None:
        """Advance virtual time to t_end, setting the sensors before every scan."""
        end_ns = int(t_end * 1e9)
        while True:
            now = self.dev.now_ns
            if now >= end_ns:
                return
            period_us = self.dev.period_us
            nxt = self.dev.next_tick_ns
            if period_us == 0 or nxt > end_ns:
                self.dev.advance_ns(end_ns - now)
                return
            if self._begins and self.dev.streaming:
                for begin in self._begins:
                    begin(nxt / 1e9)
            self._sensors_at(nxt / 1e9, period_us / 1e6)
            self.dev.advance_ns(max(nxt - now, 0))

    def _asks_diag(self, rx: bytes) -> bool:
        """Whether these host bytes finish a RUN_DIAG frame. A stopped band's inputs are otherwise
        never read, so only then is the virtual arm brought to this instant (no other command moves
        the physics' random streams)."""
        frames = list(self._rx_frames.feed(rx))  # every frame taken, so the splitter stays in step
        return any(status == FrameStatus.FRAME and p[:1] == bytes([MsgType.RUN_DIAG]) for status, p in frames)

    def _sensors_now(self) -> None:
        t = self.t_s
        if len(self._cache_t) and self._cache_t[0] <= t <= self._cache_t[-1]:  # a chunk streamed ahead
            k = int(np.argmin(np.abs(self._cache_t - t)))
            self.dev.set_sensors(self._cache_v[k], self._cache_tau[k])
            return
        self._refill(t, 0.025)
        self.dev.set_sensors(self._cache_v[0], self._cache_tau[0])

    # ---- link ----
    def pump(self, t_s: float) -> int:
        """Moves host bytes in and device bytes out; returns bytes the link still holds back."""
        cfg = self.faults_cfg
        if self.offline_until is not None:
            if t_s < self.offline_until:
                self.dev.take_tx()  # unplugged: nothing arrives anywhere
                return 0
            self.offline_until = None
            self.endpoint.open()
            self.injector.log.events.append((t_s, "reconnect"))
        if self.reboots < len(cfg.disconnects) and t_s >= cfg.disconnects[self.reboots][0]:
            self._unplug(t_s, cfg.disconnects[self.reboots][1])
            return 0
        rx = self.endpoint.read()
        while rx:
            if self.dev.period_us == 0 and self._asks_diag(rx):
                self._sensors_now()
            self.dev.rx(rx)
            rx = self.endpoint.read()
        dt = max(t_s - self._last_t, 0.0)
        self._last_t = t_s
        reading = [k for k, (at, dur) in enumerate(cfg.noreads) if at <= t_s < at + dur]
        if reading:
            if reading[0] not in self._noreads_seen:
                self._noreads_seen.add(reading[0])
                self.injector.log.noread_periods += 1
                self.injector.log.events.append((t_s, "noread"))
            return len(self._held)
        if any((t_s % every) < ms / 1000.0 for ms, every in cfg.stalls):
            if not self._stalling:
                self._stalling = True
                self.injector.log.stalls += 1
                self.injector.log.events.append((t_s, "stall"))
            return len(self._held)
        self._stalling = False
        if cfg.throttle_bt:  # the UART takes bytes from the core's Serial1 buffer only as fast as it sends
            self._budget += dt * BT_BYTES_PER_S
            room = int(self._budget) - len(self._held)
            if room > 0:
                self._held += self.injector.process(self._out(self.dev.take_tx(room), t_s), t_s)
            limit = min(len(self._held), int(self._budget))
        else:
            if len(self._held) < 65536:
                self._held += self.injector.process(self._out(self.dev.take_tx(), t_s), t_s)
            limit = len(self._held)
        n = self.endpoint.write(bytes(self._held[:limit])) if limit else 0
        del self._held[:n]
        if cfg.throttle_bt:
            self._budget -= n
            if not self._held and self.dev.tx_pending() == 0:  # idle: no credit beyond the UART's FIFO
                self._budget = min(self._budget, BT_UART_FIFO_BYTES)
        return len(self._held)

    def _out(self, data: bytes, t_s: float) -> bytes:
        return self.link_filter(data, t_s) if self.link_filter is not None else data

    def _unplug(self, t_s: float, for_s: float) -> None:
        storage = self.dev.storage()
        self.endpoint.close()
        self.dev.close()
        self.dev = self._boot(storage)  # USB-powered band: unplug is a power cycle, EEPROM survives
        self.dev.advance_ns(int(t_s * 1e9))
        self._held.clear()
        self.reboots += 1
        self.offline_until = t_s + for_s
        self.injector.log.disconnects += 1
        self.injector.log.events.append((t_s, "disconnect"))

    def close(self) -> None:
        self.endpoint.close()
        self.dev.close()
