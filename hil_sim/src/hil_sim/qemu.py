"""The band firmware as Cortex-M7 code under qemu-system-arm -M mps2-an500.

UART0 (host link) is a loopback socket bridged to a pty, so the host sees an ordinary serial port;
UART1 is the sensor feed: on each bank selection the firmware sends 0xB0|bank and this side answers
0xA0|bank twice, then the bank's 14 counts (u16 LE, by analog input), from the virtual forearm or a test
pattern."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from importlib import resources
from pathlib import Path
from typing import Any, cast

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import ADC_MAX, BAND_CHANNELS

from .endpoints import PtyEndpoint
from .forearm import Forearm, SessionFit
from .hardware import HardwareFaults, HardwareState, bank_volts
from .realism import Realism
from .scenarios import make_scenario
from .simulator import SimConfig
from .users import get_user

__all__ = ["QemuSimulator", "pattern_counts", "default_image"]

FEED_REQUEST, FEED_ANSWER = 0xB0, 0xA0
FEED_NO_BANK = 0x0F  # the firmware's "every bank off" (only DIAG reads then)


def default_image() -> Path:
    """$TELEFMG_QEMU_IMAGE, else the copy `make qemu-images` puts in this package."""
    if "TELEFMG_QEMU_IMAGE" in os.environ:
        return Path(os.environ["TELEFMG_QEMU_IMAGE"])
    return Path(str(resources.files("hil_sim") / "_native" / "band_m7.elf"))


def pattern_counts() -> np.ndarray:
    """Channel ch reads 100 + 37 ch: every value distinct, so a swapped sensor shows."""
    return (100 + 37 * np.arange(BAND_CHANNELS)).astype(np.uint16)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _connect(port: int, timeout: float = 10.0) -> socket.socket:
    deadline = time.monotonic() + timeout
    while True:
        try:
            s = socket.create_connection(("127.0.0.1", port), timeout=1.0)
            s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            return s
        except OSError:
            if time.monotonic() > deadline:
                raise TeleFMGError(
                    ErrorCode.SIM_UNAVAILABLE, f"QEMU did not open its UART socket on port {port}"
                ) from None
            time.sleep(0.05)


class _Dev:
    """What tests read back: the pty endpoint (same shape as VirtualDevice.endpoint)."""

    def __init__(self, endpoint: PtyEndpoint) -> None:
        self.endpoint = endpoint


class QemuSimulator:
    def __init__(self, cfg: SimConfig | None = None, image: str | Path | None = None, pattern: bool = False) -> None:
        self.cfg = cfg or SimConfig()
        self.image = Path(image or default_image())
        if shutil.which("qemu-system-arm") is None:
            raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, "qemu-system-arm not found: apt-get install qemu-system-arm")
        if not self.image.exists():
            raise TeleFMGError(ErrorCode.SIM_UNAVAILABLE, f"no Cortex-M7 image at {self.image}: run `make qemu-images`")
        self.pattern = pattern
        self.pty = PtyEndpoint("band")
        self.devices = {"band": _Dev(self.pty)}
        user = get_user(self.cfg.user)
        self.scenario = make_scenario(self.cfg.scenario, self.cfg.minutes, self.cfg.seed, user=user)
        realism = Realism.at(self.cfg.severity, **self.cfg.effects)
        fit = SessionFit.random(np.random.default_rng(self.cfg.seed), realism)
        self.forearm = Forearm(user, fit, self.cfg.seed, realism=realism)
        self.hardware = HardwareState(HardwareFaults.parse(self.cfg.hw), self.cfg.seed)
        self._noise = np.random.default_rng([self.cfg.seed, 45])
        self._stop = threading.Event()
        self.error: BaseException | None = None
        self.feed_requests = 0
        self._proc: subprocess.Popen[bytes] | None = None
        self._threads: list[threading.Thread] = []

    def port(self, name: str = "band") -> str:
        return self.pty.path

    @property
    def stopped(self) -> bool:
        return self._stop.is_set()

    def unplugged_for_s(self) -> float | None:
        return None  # no unplug faults under QEMU

    def start(self) -> QemuSimulator:
        p0, p1 = _free_port(), _free_port()
        cmd = [
            "qemu-system-arm",
            "-M",
            "mps2-an500",
            "-nographic",
            "-monitor",
            "none",
            "-kernel",
            str(self.image),
            "-chardev",
            f"socket,id=u0,host=127.0.0.1,port={p0},server=on,wait=on",
            "-serial",
            "chardev:u0",
            "-chardev",
            f"socket,id=u1,host=127.0.0.1,port={p1},server=on,wait=on",
            "-serial",
            "chardev:u1",
        ]
        self._proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self._host = _connect(p0)
        self._feed = _connect(p1)
        self._t0 = time.monotonic()
        for fn in (self._bridge_to_qemu, self._bridge_to_host, self._serve_feed):
            t = threading.Thread(target=self._guard(fn), daemon=True, name=f"qemu-{fn.__name__}")
            t.start()
            self._threads.append(t)
        return self

    def _guard(self, fn: Callable[[], None]) -> Callable[[], None]:
        def run() -> None:
            try:
                fn()
            except OSError:
                if not self._stop.is_set():
                    raise
            except BaseException as e:
                self.error = e

        return run

    def _bridge_to_qemu(self) -> None:
        while not self._stop.is_set():
            self.pty.wait(0.05)
            data = self.pty.read()
            if data:
                self._host.sendall(data)

    def _received(self, sock: socket.socket, size: int) -> Iterator[bytes]:
        """What QEMU sends on `sock`, chunk by chunk, until it closes or the simulator stops."""
        sock.settimeout(0.1)
        while not self._stop.is_set():
            try:
                data = sock.recv(size)
            except TimeoutError:
                continue
            if not data:
                return
            yield data

    def _bridge_to_host(self) -> None:
        for data in self._received(self._host, 4096):
            while data and not self._stop.is_set():
                n = self.pty.write(data)
                data = data[n:]
                if data:
                    time.sleep(0.001)

    def _bank_counts(self, bank: int) -> np.ndarray:
        hw = self.hardware.faults
        if self.pattern:
            counts = pattern_counts()
        else:
            t = np.array([time.monotonic() - self._t0])
            v, tau = self.forearm.sensor_volts(self.scenario.sample(t))
            if hw:  # the circuit's faults: each answer is a new sample of a noisy one
                v, _ = self.hardware.apply(v, tau, t)
                noisy = v[0] + self._noise.normal(0.0, 1.0, 28) * hw.read_noise_v()
                volts = bank_volts(noisy, None if bank == FEED_NO_BANK else bank, hw.stuck_bank)
                return cast(np.ndarray, np.clip(np.round(volts / 3.3 * ADC_MAX), 0, ADC_MAX).astype(np.uint16))
            counts = np.clip(np.round(v[0] / 3.3 * ADC_MAX), 0, ADC_MAX).astype(np.uint16)
        if bank == FEED_NO_BANK:  # every bank off: the pull-downs
            return np.zeros(14, np.uint16)
        inputs = np.arange(14)  # channel -> (bank, input): rows 2 bank + input // 7, col input % 7
        return cast(np.ndarray, counts[(bank * 2 + inputs // 7) * 7 + inputs % 7])

    def _serve_feed(self) -> None:
        for req in self._received(self._feed, 64):
            for b in req:
                if b & 0xF0 == FEED_REQUEST:
                    self.feed_requests += 1
                    bank = b & 0x0F
                    self._feed.sendall(
                        bytes([FEED_ANSWER | bank] * 2) + self._bank_counts(bank).astype("<u2").tobytes()
                    )

    def stop(self) -> None:
        self._stop.set()
        for s in (getattr(self, "_host", None), getattr(self, "_feed", None)):
            if s is not None:
                s.close()
        if self._proc is not None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._proc.kill()
        self.pty.close()

    def fault_logs(self) -> dict[str, Any]:
        return {}

    def __enter__(self) -> QemuSimulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
