"""The band's parts of the page's state, as JSON-ready values: the newest frame, the link's counters,
the device and its baseline."""

from __future__ import annotations

import time

from telefmg import Device, Frames
from telefmg.protocol import ADC_MAX, Flag

__all__ = ["frame_json", "link_json", "device_json", "SATURATED"]

SATURATED = ADC_MAX - 15  # counts: a cell drawn as saturated (firmware board.hpp kSaturationThreshold)


def frame_json(f: Frames) -> dict:
    raw = f.raw[-1]
    return {
        "seq": int(f.seq[-1]),
        "raw": raw.tolist(),
        "calibrated": [round(float(x), 1) for x in f.calibrated[-1]],
        "saturated": (raw >= SATURATED).tolist(),
        "baseline_applied": bool(f.flags[-1] & Flag.BASELINE_APPLIED),
    }


def link_json(band: Device, rate_measured: float) -> dict:
    st = band.stats
    return {
        "rate_requested": band.rate_hz or 0,
        "rate_measured": rate_measured,
        "frames": st.frames,
        "frames_lost": st.frames_lost,
        "device_dropped": st.device_dropped,
        "crc_errors": st.crc_errors,
        "reconnects": st.reconnects,
        "connected": band.connected,
    }


def device_json(band: Device, baseline_t: float) -> dict:
    info = band.info
    return {
        "kind": info.kind,
        "firmware": ".".join(map(str, info.firmware_version)),
        "link": info.link.name.lower(),
        "rate_max": min(info.rate_max, info.rate_link_max),
        "baseline_id": band.baseline.id,
        "baseline_valid": band.baseline.valid,
        "baseline_age_s": round(time.time() - baseline_t, 1),
    }


def selftest_json(port: str) -> dict | None:
    """The last `telefmg selftest` of this port: whether it passed and which cells to distrust."""
    from telefmg.selftest.store import last_result

    last = last_result(port)
    if last is None:
        return None
    return {
        "passed": bool(last.get("passed")),
        "when": last.get("when"),
        "distrusted": [int(c) for c in last.get("distrusted_cells", [])],
        "findings": list(last.get("findings", []))[:8],
    }


class SelftestWatch:
    """selftest_json of a port, read again at most every REREAD_S: a self-test run beside the view
    shows within seconds, and a page's 30 updates a second do not each read the file."""

    REREAD_S = 3.0

    def __init__(self, port: str) -> None:
        self.port, self._at = port, -1e9
        self._last: dict | None = None

    def get(self) -> dict | None:
        now = time.monotonic()
        if now - self._at > self.REREAD_S:
            self._at, self._last = now, selftest_json(self.port)
        return self._last
