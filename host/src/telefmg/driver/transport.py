"""Opening a port: a device path, a COM name, or any pyserial URL. URL schemes beyond pyserial's own
come from installed packages through the `telefmg.serial_urls` entry point group (the emulator adds
`sim://` that way), so the driver names none of them."""

from __future__ import annotations

import os
from importlib.metadata import entry_points
from typing import Any

import serial
import serial.tools.list_ports

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["open_port", "list_ports", "url_schemes", "TEENSY_VID"]

TEENSY_VID = 0x16C0  # PJRC; PIDs 0x0483 (serial), 0x0489 (serial+...), 0x0478 (bootloader)
ENTRY_POINT_GROUP = "telefmg.serial_urls"
_registered: dict[str, str] | None = None


def url_schemes() -> dict[str, str]:
    """Extra URL schemes: name -> the package holding its pyserial `protocol_<name>` module. The first
    call adds those packages to pyserial's `protocol_handler_packages`."""
    global _registered
    if _registered is None:
        _registered = {ep.name: ep.value for ep in entry_points(group=ENTRY_POINT_GROUP)}
        for package in _registered.values():
            if package not in serial.protocol_handler_packages:
                serial.protocol_handler_packages.append(package)
    return _registered


def list_ports() -> list[dict[str, Any]]:
    out = []
    for p in serial.tools.list_ports.comports():
        out.append(
            {
                "device": p.device,
                "description": p.description or "",
                "vid_pid": f"{p.vid:04X}:{p.pid:04X}" if p.vid is not None else "",
                "teensy": p.vid == TEENSY_VID,
            }
        )
    return out


def _not_found(url: str) -> TeleFMGError:
    names = [p["device"] for p in list_ports()]
    hint = f"ports here: {', '.join(names)}" if names else "no serial ports found (is the band plugged in?)"
    return TeleFMGError(ErrorCode.PORT_NOT_FOUND, f"no such port {url!r}; {hint}; or use sim:// for the emulator")


def open_port(url: str, timeout: float = 0.05) -> serial.Serial:
    """An open pyserial port for url; TeleFMGError with a code for a missing, busy or unknown port."""
    is_url = "://" in url
    if not is_url and not os.path.exists(url) and not url.upper().startswith("COM"):
        raise _not_found(url)
    schemes = url_schemes()
    try:
        ser = serial.serial_for_url(url, baudrate=115200, timeout=timeout, write_timeout=1.0, do_not_open=True)
    except ValueError as e:  # pyserial: an unknown scheme or a malformed URL
        scheme = url.split("://", 1)[0]
        hint = " (the emulator: pip install telefmg-sim)" if scheme == "sim" and "sim" not in schemes else ""
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"cannot open {url!r}: {e}{hint}") from None
    try:
        if hasattr(ser, "exclusive") and not is_url:
            ser.exclusive = True
        ser.open()
        return ser
    except (serial.SerialException, OSError) as e:
        text = str(e).lower()
        code = ErrorCode.PORT_BUSY if "busy" in text or "lock" in text else ErrorCode.PORT_NOT_FOUND
        raise TeleFMGError(code, f"cannot open {url!r}: {e}") from None
