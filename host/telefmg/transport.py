"""Opening a port: any pyserial URL or device path, or `sim://` for the in-process emulator."""
from __future__ import annotations

import os
from urllib.parse import parse_qs, urlparse

import serial
import serial.tools.list_ports

from .errors import ErrorCode, TeleFMGError

__all__ = ["open_serial", "list_ports", "parse_sim_url", "TEENSY_VID"]

TEENSY_VID = 0x16C0  # PJRC; PIDs 0x0483 (serial), 0x0489 (serial+...), 0x0478 (bootloader)


def list_ports() -> list[dict]:
    out = []
    for p in serial.tools.list_ports.comports():
        out.append({"device": p.device, "description": p.description or "",
                    "vid_pid": f"{p.vid:04X}:{p.pid:04X}" if p.vid is not None else "",
                    "teensy": p.vid == TEENSY_VID})
    return out


def parse_sim_url(url: str) -> dict:
    """`sim://?user=user2&seed=3&faults=loss=1&scenario=gestures&realtime=0&device=glove`."""
    q = parse_qs(urlparse(url).query, keep_blank_values=True)
    opts = {k: v[-1] for k, v in q.items()}
    known = {"user", "seed", "faults", "glove_faults", "scenario", "realtime", "device", "minutes", "firmware"}
    unknown = set(opts) - known
    if unknown:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT,
                           f"unknown sim:// option(s) {', '.join(sorted(unknown))}; known: {', '.join(sorted(known))}")
    return opts


def open_serial(url: str, timeout: float = 0.05) -> serial.SerialBase:
    """A pyserial port for url (path, COM name, loop://, socket://, rfc2217://, ...)."""
    is_url = "://" in url
    if not is_url and not os.path.exists(url) and not url.upper().startswith("COM"):
        names = [p["device"] for p in list_ports()]
        hint = f"ports here: {', '.join(names)}" if names else "no serial ports found (is the band plugged in?)"
        raise TeleFMGError(ErrorCode.PORT_NOT_FOUND, f"no such port {url!r}; {hint}; or use sim:// for the emulator")
    try:
        ser = serial.serial_for_url(url, baudrate=115200, timeout=timeout, write_timeout=1.0, do_not_open=True)
        if hasattr(ser, "exclusive") and not is_url:
            ser.exclusive = True
        ser.open()
        return ser
    except serial.SerialException as e:
        code = ErrorCode.PORT_BUSY if "busy" in str(e).lower() or "lock" in str(e).lower() else ErrorCode.PORT_NOT_FOUND
        raise TeleFMGError(code, f"cannot open {url!r}: {e}") from None
