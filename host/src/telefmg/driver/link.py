"""The byte pipe to one device: opens a port, reads and writes, and when the port goes away waits
for it to come back (a replugged band gets a new device node under the same name)."""

from __future__ import annotations

import threading
import time

import serial

from telefmg.errors import ErrorCode, TeleFMGError

from .transport import open_port

__all__ = ["Link", "PortLost"]

REOPEN_POLL_S = 0.05  # a vanished port is tried this often, so streaming resumes soon after it returns


class PortLost(ConnectionError):
    """The port stopped answering (unplugged, closed by the other end, an I/O error)."""


class Link:
    def __init__(self, url: str, *, read_timeout: float = 0.05) -> None:
        self.url = url
        self._read_timeout = read_timeout
        self._port = open_port(url, timeout=read_timeout)
        self._write_lock = threading.Lock()

    def read(self, coalesce_s: float = 0.0) -> bytes:
        """Whatever is waiting, blocking up to the read timeout for the first byte; with coalesce_s,
        waits that long after the first byte for more (fewer, larger batches)."""
        try:
            data = self._port.read(max(1, self._port.in_waiting))
            if data and coalesce_s > 0:
                time.sleep(coalesce_s)
                data += self._port.read(self._port.in_waiting)
        except (serial.SerialException, OSError) as e:
            raise PortLost(f"port {self.url} lost: {e}") from None
        return data

    def write(self, data: bytes) -> None:
        with self._write_lock:
            try:
                self._port.write(data)
                self._port.flush()
            except (serial.SerialException, OSError) as e:
                raise TeleFMGError(ErrorCode.DISCONNECTED, f"port {self.url} went away: {e}") from None

    def cancel_read(self) -> None:
        """Wakes a read() blocked waiting for a first byte, where the port can (pyserial's POSIX ports
        and sim://); elsewhere that read ends at its timeout."""
        cancel = getattr(self._port, "cancel_read", None)
        if cancel is not None:
            try:
                cancel()
            except (serial.SerialException, OSError, AttributeError):
                pass  # closed or half-open: its read ends on its own

    def reopen(self, stop: threading.Event) -> bool:
        """Closes the lost port and polls until it opens again; False if stop was set first."""
        self.close()
        while not stop.wait(REOPEN_POLL_S):
            try:
                self._port = open_port(self.url, timeout=self._read_timeout)
                return True
            except TeleFMGError:
                continue
        return False

    def close(self) -> None:
        try:
            self._port.close()
        except (serial.SerialException, OSError):
            pass  # already gone: nothing left to release
