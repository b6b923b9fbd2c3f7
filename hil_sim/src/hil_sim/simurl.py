"""`sim://` URLs: every option parsed and checked here, so a bad one is refused with its allowed range.

sim://?user=user2&seed=3&scenario=gestures&minutes=5&realtime=1&device=band&firmware=native
       &faults=loss=1,flip=0.5&glove_faults=...
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any
from urllib.parse import parse_qs, urlparse

from telefmg.errors import ErrorCode, TeleFMGError

from .faults import FaultConfig
from .hardware import HELP as HARDWARE_HELP
from .hardware import HardwareFaults
from .scenarios import SCENARIOS
from .simulator import SimConfig
from .users import USER_NAMES_HELP, is_user_name

__all__ = ["SimUrl", "parse_sim_url", "OPTIONS"]

OPTIONS = {
    "user": f"{USER_NAMES_HELP} (default train)",
    "seed": "a whole number >= 0 (default 0)",
    "scenario": f"one of {', '.join(SCENARIOS)} (default protocol)",
    "minutes": "scenario length, a number > 0 and <= 100000 (default 600)",
    "realtime": "1 (default) or 0: virtual time as fast as possible",
    "device": "band (default) or glove",
    "firmware": "native (default: the core built for this PC) or qemu (the Cortex-M7 image, band only)",
    "faults": "band link faults, e.g. loss=1,flip=0.5,stall=200@5,disconnect=10:2",
    "glove_faults": "glove link faults, same form",
    "hw": f"a hand-built band's wiring faults: {HARDWARE_HELP}",
    "replay": "a recording (.h5, docs/RECORDING.md) whose counts drive the band and glove through the firmware core",
    "session": "with replay: which session of the file (default: the first)",
    "speed": "with replay: its clock against the emulator's, a number > 0 and <= 100 (default 1)",
    "loop": "with replay: 1 starts it again at its end, 0 (default) holds its last frame",
    "severity": "strength of the non-idealities, 0 .. 1 (default: the calibrated one)",
    "model": "a model blob (.fmgm, telefmg export --on-device) in the band's flash, run by the band itself",
}


@dataclass(frozen=True)
class SimUrl:
    config: SimConfig
    device: str
    firmware: str

    @property
    def key(self) -> tuple[Any, ...]:
        """Band and glove URLs that differ only in `device` share one emulator (one virtual hand)."""
        c = self.config
        return (
            c.user,
            c.seed,
            c.scenario,
            c.minutes,
            c.realtime,
            c.faults,
            c.glove_faults,
            c.severity,
            c.hw,
            c.replay,
            c.replay_session,
            c.speed,
            c.loop,
            c.model,
            self.firmware,
        )


def _bad(name: str, value: str) -> TeleFMGError:
    return TeleFMGError(
        ErrorCode.BAD_ARGUMENT, f"sim:// option {name}={value!r} is not allowed: {name} is {OPTIONS[name]}"
    )


def _number(opts: dict[str, Any], name: str, default: float, lo: float, hi: float, whole: bool = False) -> float:
    text = opts.get(name)
    if text is None:
        return default
    try:
        value = int(text) if whole else float(text)
    except ValueError:
        raise _bad(name, text) from None
    if not math.isfinite(value) or not lo <= value <= hi:
        raise _bad(name, text)
    return value


def parse_sim_url(url: str) -> SimUrl:
    parts = urlparse(url)
    if parts.scheme.lower() != "sim" or parts.netloc or parts.path not in ("", "/"):
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"{url!r}: a sim URL is sim://?option=value&...")
    q = parse_qs(parts.query, keep_blank_values=True)
    repeated = sorted(k for k, v in q.items() if len(v) > 1)
    if repeated:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"sim:// option(s) given twice: {', '.join(repeated)}")
    opts = {k: v[0] for k, v in q.items()}
    unknown = sorted(set(opts) - set(OPTIONS))
    if unknown:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"unknown sim:// option(s) {', '.join(unknown)}; known: "
            + "; ".join(f"{k}: {v}" for k, v in OPTIONS.items()),
        )
    for name, allowed in (
        ("scenario", SCENARIOS),
        ("device", ("band", "glove")),
        ("firmware", ("native", "qemu")),
        ("realtime", ("0", "1", "true", "false")),
        ("loop", ("0", "1")),
    ):
        if name in opts and opts[name] not in allowed:
            raise _bad(name, opts[name])
    if "user" in opts and not is_user_name(opts["user"]):
        raise _bad("user", opts["user"])
    FaultConfig.parse(opts.get("faults", ""))  # refused here, before anything starts
    FaultConfig.parse(opts.get("glove_faults", ""))
    HardwareFaults.parse(opts.get("hw", ""))
    minutes = _number(opts, "minutes", 600.0, 0.0, 1e5)
    if minutes <= 0:
        raise _bad("minutes", opts["minutes"])
    cfg = SimConfig(
        user=opts.get("user", "train"),
        seed=int(_number(opts, "seed", 0, 0, 2**31 - 1, whole=True)),
        scenario=opts.get("scenario", "protocol"),
        minutes=minutes,
        realtime=opts.get("realtime", "1") in ("1", "true"),
        faults=opts.get("faults", ""),
        glove_faults=opts.get("glove_faults", ""),
        severity=_number(opts, "severity", 0.0, 0.0, 1.0) if "severity" in opts else None,
        model=opts.get("model", ""),
        hw=opts.get("hw", ""),
        replay=opts.get("replay", ""),
        replay_session=opts.get("session", ""),
        speed=_number(opts, "speed", 1.0, 1e-3, 100.0),
        loop=opts.get("loop", "0") == "1",
    )
    for name in ("session", "speed", "loop"):
        if name in opts and not cfg.replay:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"sim:// option {name} goes with replay=FILE.h5")
    sim = SimUrl(cfg, opts.get("device", "band"), opts.get("firmware", "native"))
    if sim.firmware == "qemu":
        for name, why in (
            ("device", "the QEMU image is the band"),
            ("faults", "faults are injected by the native emulator's link"),
            ("glove_faults", "the QEMU image is the band"),
            ("realtime", "QEMU runs in real time"),
            ("model", "upload it with telefmg upload-model (the QEMU image takes uploads)"),
            ("replay", "a replay runs on the native core"),
        ):
            if (
                name in opts
                and not (name == "device" and opts[name] == "band")
                and not (name == "realtime" and opts[name] in ("1", "true"))
            ):
                raise TeleFMGError(
                    ErrorCode.BAD_ARGUMENT, f"sim:// option {name} does not go with firmware=qemu: {why}"
                )
    return sim
