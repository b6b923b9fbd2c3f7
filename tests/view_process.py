"""`telefmg view` as a subprocess for the page's tests: started, the URL it prints read (with its
token), its port listening; and waiting until the page shows something."""

import subprocess
import sys
import time
from pathlib import Path

from loopback import wait_listening

CLI = [str(Path(sys.executable).with_name("telefmg"))]


def serve_view(args: list[str], http_port: int) -> tuple[subprocess.Popen, str]:
    """The running view and its URL (`http://127.0.0.1:PORT/?token=...`)."""
    p = subprocess.Popen(
        CLI + ["view", "--http-port", str(http_port), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    line = p.stdout.readline()
    assert f"http://127.0.0.1:{http_port}/?token=" in line, line + p.stderr.read()
    wait_listening(http_port, 10, "the page")
    return p, line.split()[2]


def token_of(url: str) -> str:
    return url.split("?token=")[1]


def wait_for(predicate, timeout: float = 10.0, every: float = 0.1):
    """predicate's first truthy value, polled every `every` s for up to `timeout` s."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        time.sleep(every)
    raise AssertionError("the page never showed it")
