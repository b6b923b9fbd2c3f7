"""Loopback helpers the suites that start servers share (importable: pytest.ini puts tests/ on the path)."""

import socket
import time

__all__ = ["free_port", "wait_listening"]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_listening(port: int, timeout_s: float, what: str, every_s: float = 0.05) -> None:
    """Until something accepts connections on 127.0.0.1:port (poll it rather than trust a log line's timing)."""
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            return
        except OSError:
            assert time.monotonic() < deadline, f"{what} never listened on port {port}"
            time.sleep(every_s)
