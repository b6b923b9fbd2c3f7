"""Where a simulated device's link comes out: a pseudo-terminal (with a stable symlink), a loopback
TCP socket, or an in-memory pipe. All non-blocking; write() returns what was taken."""

from __future__ import annotations

import errno
import os
import select
import socket
import tempfile
import termios
import tty
from collections import deque

__all__ = ["PtyEndpoint", "TcpEndpoint", "MemoryEndpoint", "Endpoint"]


class PtyEndpoint:
    """A pty whose slave any pyserial client opens like a real port. `path` is a symlink that
    survives a simulated unplug (the pts number changes, the symlink name does not)."""

    def __init__(self, name: str, directory: str | None = None) -> None:
        self.dir = directory or tempfile.mkdtemp(prefix="telefmg-sim-")
        self.path = os.path.join(self.dir, name)
        self.master = self.slave = -1
        self.open()

    def open(self) -> None:
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)  # the end we keep open must not translate \n or echo
        attrs = termios.tcgetattr(self.slave)
        attrs[3] &= ~termios.ECHO
        termios.tcsetattr(self.slave, termios.TCSANOW, attrs)
        os.set_blocking(self.master, False)
        self._readable = select.poll()  # asked before each read: an empty read's exception costs more
        self._readable.register(self.master, select.POLLIN)
        self.pts = os.ttyname(self.slave)
        tmp = self.path + ".tmp"
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(self.pts, tmp)
        os.replace(tmp, self.path)

    @property
    def connected(self) -> bool:
        return self.master >= 0

    def close(self) -> None:
        if os.path.lexists(self.path):
            os.unlink(self.path)
        for fd in (self.master, self.slave):
            if fd >= 0:
                os.close(fd)
        self.master = self.slave = -1

    def read(self) -> bytes:
        if self.master < 0 or not self._readable.poll(0):
            return b""
        try:
            return os.read(self.master, 65536)
        except (BlockingIOError, InterruptedError):
            return b""
        except OSError as e:
            if e.errno == errno.EIO:
                return b""
            raise

    def write(self, data: bytes) -> int:
        if self.master < 0 or not data:
            return 0
        try:
            return os.write(self.master, data)
        except (BlockingIOError, InterruptedError):
            return 0

    def fileno(self) -> int:
        return self.master

    def fds(self) -> list[int]:
        """What a host's bytes wake: the pty's master side."""
        return [self.master] if self.master >= 0 else []

    def wait(self, timeout: float) -> None:
        if self.master >= 0:
            select.select([self.master], [], [], timeout)


class TcpEndpoint:
    """Loopback TCP server for one client at a time (pyserial `socket://127.0.0.1:PORT`)."""

    def __init__(self, port: int = 0, host: str = "127.0.0.1") -> None:
        self._srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._srv.bind((host, port))
        self._srv.listen(1)
        self._srv.setblocking(False)
        self.port = self._srv.getsockname()[1]
        self.path = f"socket://{host}:{self.port}"
        self._conn: socket.socket | None = None

    @property
    def connected(self) -> bool:
        return True

    def _accept(self) -> None:
        if self._conn is None:
            try:
                self._conn, _ = self._srv.accept()
                self._conn.setblocking(False)
                self._conn.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            except BlockingIOError:
                pass

    def read(self) -> bytes:
        self._accept()
        if self._conn is None:
            return b""
        try:
            data = self._conn.recv(65536)
        except BlockingIOError:
            return b""
        except OSError:
            data = b""
        if not data:
            self._conn.close()
            self._conn = None
        return data

    def write(self, data: bytes) -> int:
        self._accept()
        if self._conn is None or not data:
            return len(data)  # nobody connected: bytes go nowhere, as on an unopened port
        try:
            return self._conn.send(data)
        except BlockingIOError:
            return 0
        except OSError:
            self._conn.close()
            self._conn = None
            return len(data)

    def open(self) -> None:
        pass

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def shutdown(self) -> None:
        self.close()
        self._srv.close()

    def fds(self) -> list[socket.socket]:
        return [self._srv] + ([self._conn] if self._conn else [])

    def wait(self, timeout: float) -> None:
        select.select(self.fds(), [], [], timeout)


class MemoryEndpoint:
    """In-process link for dataset generation and tests: the host side reads `outbox` directly."""

    def __init__(self) -> None:
        self.inbox: deque[bytes] = deque()
        self.outbox = bytearray()
        self.path = "memory"
        self.connected = True

    def read(self) -> bytes:
        return self.inbox.popleft() if self.inbox else b""

    def write(self, data: bytes) -> int:
        self.outbox += data
        return len(data)

    def open(self) -> None:
        self.connected = True

    def close(self) -> None:
        self.connected = False

    def fds(self) -> list[int]:
        return []

    def wait(self, timeout: float) -> None:
        pass


Endpoint = PtyEndpoint | TcpEndpoint | MemoryEndpoint  # where a virtual device's bytes go
