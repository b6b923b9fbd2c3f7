"""Who may talk to the view, and what they may say. A WebSocket is not bound by the same-origin rule, so
any page in the person's browser could open one: the Origin must be the page's own, a per-run token
(printed in the URL at start) must come with every request for data, and every command is checked
against its schema before anything runs."""

from __future__ import annotations

import hmac
import ipaddress
import re
import secrets
from pathlib import Path
from urllib.parse import urlsplit

__all__ = ["Access", "CommandError", "validate_command", "new_token", "is_loopback", "RECORDING_NAME"]

RECORDING_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,99}$")  # a plain file name: no separators
LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")


def new_token() -> str:
    return secrets.token_urlsafe(24)


def is_loopback(host: str) -> bool:
    if host in LOOPBACK_NAMES:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class Access:
    """Origin and token checks for one run of the view; token None (`--no-token`) checks the origin only."""

    def __init__(self, token: str | None, loopback_only: bool) -> None:
        self.token, self.loopback_only = token, loopback_only

    def refusal(self, host_header: str, origin: str | None, token: str | None) -> str | None:
        """Why a request is refused (None: allowed). host_header: what the browser asked for (host:port)."""
        host = urlsplit(f"//{host_header}").hostname or ""
        if self.loopback_only and not is_loopback(host):  # a rebound DNS name pointing at 127.0.0.1
            return f"host {host_header!r} is not this machine's loopback address"
        if origin is not None:  # browsers always send it on a WebSocket; other programs may not
            o = urlsplit(origin)
            if o.scheme not in ("http", "https") or o.netloc.lower() != host_header.lower():
                return f"origin {origin!r} is not this page's ({host_header})"
        if self.token is not None and not hmac.compare_digest((token or "").encode(), self.token.encode()):
            return "missing or wrong token: open the URL `telefmg view` printed (it ends in ?token=...)"
        return None


class CommandError(ValueError):
    """A command refused before it ran; its text says what was wrong and what is allowed."""


_SCHEMAS: dict[str, dict[str, type]] = {
    "start": {"rate": int},
    "stop": {},
    "baseline": {},
    "record_start": {"name": str},
    "record_stop": {},
    "calibrate": {"name": str},
}


def _name(value: str, what: str) -> str:
    if ".." in value or not RECORDING_NAME.match(value):
        raise CommandError(
            f"{what} {value!r} is not a plain file name: letters, digits, '.', '_' and '-' only, no folders "
            "and no '..' (it is written in the view's data folder)"
        )
    return value


def validate_command(msg: object, rate_max: int, data_dir: Path) -> dict:
    """The command as the monitor runs it, or CommandError. Paths become files under data_dir."""
    if not isinstance(msg, dict):
        raise CommandError(f"a command is a JSON object with an 'action', not {type(msg).__name__}")
    action = msg.get("action")
    if action not in _SCHEMAS:
        raise CommandError(f"unknown action {action!r}; known: {', '.join(_SCHEMAS)}")
    schema = _SCHEMAS[action]
    extra = sorted(set(msg) - set(schema) - {"action"})
    if extra:
        raise CommandError(f"{action} takes {', '.join(schema) or 'no fields'}, not {', '.join(extra)}")
    for key, kind in schema.items():
        if key in msg and (type(msg[key]) is not kind):  # bool is not an int here
            raise CommandError(f"{action}: {key} must be {'a whole number' if kind is int else 'a string'}")
    cmd: dict = {"action": action}
    if action == "start":
        rate = msg.get("rate")
        if rate is not None and not 1 <= rate <= rate_max:
            raise CommandError(f"start: rate {rate} Hz is outside the band's 1..{rate_max} Hz")
        cmd["rate"] = rate
    elif action == "record_start":
        name = _name(str(msg.get("name", "")), "recording")
        if not name.endswith(".h5"):
            raise CommandError("record_start: name the recording NAME.h5")
        cmd["path"] = str(data_dir / name)
    elif action == "calibrate":
        name = _name(str(msg.get("name", "")), "calibrated model")
        if name.endswith((".h5", ".onnx", ".pt")):
            raise CommandError("calibrate: name the calibrated model NAME (NAME.step.onnx and NAME.pt are written)")
        cmd["out"] = str(data_dir / name)
    return cmd
