"""`telefmg view --on-device`: the band's own model, streamed as ANGLES beside DATA; the page shows the
newest, warming up for the first frames of each stream (they rest on zero history)."""

from __future__ import annotations

from telefmg.driver import WARMUP_FRAMES, Band

__all__ = ["BandModel"]


class BandModel:
    def __init__(self, band: Band) -> None:
        self.band = band
        self.seen = 0  # ANGLES of this stream

    def start(self, rate: int | None) -> int:
        """DATA and ANGLES, at the model's rate when not given (the band names it)."""
        got = self.band.start_angles(rate, data=True)
        self.seen = 0
        return got

    def take(self) -> tuple[list[float], bool] | None:
        """The newest of the ANGLES that came since the last look, and whether the model still warms up."""
        got = self.band.read_angles(10**9, timeout=0)
        if not len(got):
            return None
        self.seen += len(got)
        return [float(a) for a in got.angles[-1]], self.seen <= WARMUP_FRAMES
