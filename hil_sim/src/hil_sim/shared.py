"""Emulators shared by every port opened on the same sim:// options, so a band URL and a glove URL
see one virtual hand. An emulator stops when its last port closes, except while one of its devices
is unplugged by a fault: then it waits for the replug (the host reopening the port finds the same
session, as it would find the same band)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .qemu import QemuSimulator
    from .simulator import Simulator
import threading
from typing import Any

from .simurl import SimUrl

__all__ = ["acquire", "release"]

REPLUG_GRACE_S = 2.0
_lock = threading.Lock()
_sims: dict[tuple[Any, ...], list[Any]] = {}  # key -> [simulator, open ports]


def _start(url: SimUrl) -> Simulator | QemuSimulator:
    if url.firmware == "qemu":
        from .qemu import QemuSimulator

        return QemuSimulator(url.config).start()
    from .simulator import Simulator

    return Simulator(url.config).start()


def acquire(url: SimUrl) -> Simulator | QemuSimulator:
    with _lock:
        entry = _sims.get(url.key)
        if entry is None or entry[0].error is not None or entry[0].stopped:
            entry = _sims[url.key] = [_start(url), 0]
        entry[1] += 1
        sim: Simulator | QemuSimulator = entry[0]
        return sim


def _stop_if_unused(key: tuple[Any, ...], sim: Simulator | QemuSimulator) -> None:
    with _lock:
        entry = _sims.get(key)
        if entry is None or entry[0] is not sim or entry[1] > 0:
            return
        del _sims[key]
    sim.stop()


def release(url: SimUrl, sim: Simulator | QemuSimulator) -> None:
    with _lock:
        entry = _sims.get(url.key)
        if entry is None or entry[0] is not sim:
            return
        entry[1] -= 1
        if entry[1] > 0:
            return
        wait = sim.unplugged_for_s()
    if wait is None:
        _stop_if_unused(url.key, sim)
    else:
        timer = threading.Timer(wait + REPLUG_GRACE_S, _stop_if_unused, (url.key, sim))
        timer.daemon = True
        timer.start()
