"""`sim://` as a pyserial port: `serial.serial_for_url("sim://?user=user2")` starts (or joins) the
emulator for those options and returns a port object like any other, reading and writing the
emulated device's pseudo-terminal. Options: hil_sim.simurl."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hil_sim.qemu import QemuSimulator
    from hil_sim.simulator import Simulator
import serial

from .. import shared
from ..simurl import parse_sim_url

__all__ = ["Serial"]


class Serial(serial.SerialBase):
    """The emulated band or glove behind a sim:// URL."""

    def open(self) -> None:
        if self.port is None:
            raise serial.SerialException("port must be configured before it can be used")
        if self.is_open:
            raise serial.SerialException("port already open")
        url = parse_sim_url(self.port)  # TeleFMGError with the allowed range for a bad option
        self._url = url
        self._sim = shared.acquire(url)
        try:
            self._inner = serial.Serial(
                self._sim.port(url.device), timeout=self.timeout, write_timeout=self.write_timeout
            )
        except (serial.SerialException, OSError) as e:
            shared.release(url, self._sim)
            raise serial.SerialException(f"{self.port}: the emulated {url.device} is not there ({e})") from None
        self.is_open = True

    def close(self) -> None:
        if not self.is_open:
            return
        self.is_open = False
        try:
            self._inner.close()
        finally:
            shared.release(self._url, self._sim)

    def _reconfigure_port(self, force_update: bool = False) -> None:
        if self.is_open:
            self._inner.timeout, self._inner.write_timeout = self.timeout, self.write_timeout

    def from_url(self, url: str) -> str:
        parse_sim_url(url)
        return url

    @property
    def in_waiting(self) -> int:
        return self._inner.in_waiting

    def read(self, size: int = 1) -> bytes:
        if not self.is_open:
            raise serial.PortNotOpenError()
        return self._inner.read(size)

    def write(self, data: bytes) -> int | None:  # type: ignore[override]  # pyserial takes any buffer
        if not self.is_open:
            raise serial.PortNotOpenError()
        return self._inner.write(data)

    def cancel_read(self) -> None:
        """Wakes a read blocked on the pseudo-terminal (pyserial's own, so a closing driver need
        not wait out its read timeout)."""
        self._inner.cancel_read()

    def flush(self) -> None:
        self._inner.flush()

    def reset_input_buffer(self) -> None:
        self._inner.reset_input_buffer()

    def reset_output_buffer(self) -> None:
        self._inner.reset_output_buffer()

    def fileno(self) -> int:
        return self._inner.fileno()

    @property
    def simulator(self) -> Simulator | QemuSimulator:
        """The emulator behind this port (its scenario is the virtual user's ground truth)."""
        return self._sim
