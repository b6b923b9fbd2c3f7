"""The host side of a device's byte stream, with no I/O and no threads, so the device reader and the
emulator's dataset writer decode the same way: bytes -> DATA batches and messages (StreamDecoder),
batches -> calibrated, timestamped Frames with loss accounting (FrameAssembler)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from telefmg.protocol import Flag, Message
from telefmg.protocol.batch import DataBatch, decode_data_frames

from .frames import Frames
from .info import Baseline, HostStats
from .timesync import ClockSync, Unwrapper

__all__ = ["Decoded", "StreamDecoder", "FrameAssembler"]


@dataclass
class Decoded:
    batch: DataBatch
    messages: list[Message] = field(default_factory=list)
    corrupt: int = 0


class StreamDecoder:
    """Feed bytes in any chunking; each call returns what the complete frames so far decode to."""

    def __init__(self, n_channels: int) -> None:
        self.n_channels = n_channels
        self._buf = bytearray()

    def feed(self, data: bytes) -> Decoded:
        self._buf += data
        batch, others, corrupt, tail = decode_data_frames(self._buf, self.n_channels)
        del self._buf[:tail]
        return Decoded(batch, others, corrupt)

    def clear(self) -> None:
        self._buf.clear()


class FrameAssembler:
    """DATA batches -> Frames: sequence and clock unwrapping, gap and drop counting, device-to-host
    time (ClockSync on arrival times, or a fixed epoch for virtual-time sessions), baseline subtraction."""

    def __init__(
        self, grid_shape: tuple[int, int], stats: HostStats | None = None, t0_epoch: float | None = None
    ) -> None:
        self.grid_shape = grid_shape
        self.stats = stats if stats is not None else HostStats()
        self.t0_epoch = t0_epoch
        self.baselines: dict[int, Baseline] = {}
        self.current: Baseline | None = None
        self._seq, self._t = Unwrapper(), Unwrapper()
        self._clock = ClockSync()
        self._last_seq: int | None = None

    def add_baseline(self, b: Baseline) -> None:
        self.baselines[b.id] = b
        self.current = b

    def reset(self) -> None:
        """After a reconnect the device counts from scratch."""
        self._seq.reset()
        self._t.reset()
        self._clock.reset()
        self._last_seq = None

    def _count_losses(self, seq: np.ndarray, dropped: np.ndarray) -> None:
        prev = np.concatenate([[seq[0] - 1 if self._last_seq is None else self._last_seq], seq[:-1]])
        gap = seq - prev - 1
        gap_mask = gap > 0
        if gap_mask.any():
            self.stats.sequence_gaps += int(gap_mask.sum())
            self.stats.frames_lost += int(np.maximum(gap - dropped.astype(np.int64), 0)[gap_mask].sum())
        self.stats.device_dropped += int(dropped.sum())
        self._last_seq = int(seq[-1])
        self.stats.frames += len(seq)

    def _host_times(self, dev_s: np.ndarray, t_arrival: float) -> tuple[np.ndarray, np.ndarray]:
        if self.t0_epoch is not None:
            t = self.t0_epoch + dev_s
            return t, t
        arrival = np.full(len(dev_s), t_arrival)
        self._clock.update(dev_s, arrival)
        t_host = self._clock.to_host(dev_s)
        return np.where(np.isnan(t_host), arrival, np.minimum(t_host, arrival)), arrival

    def build(self, b: DataBatch, t_arrival: float = 0.0) -> tuple[Frames, set[int]]:
        """Frames of the batch, and the baseline ids it uses that this side has not been told of."""
        seq = self._seq(b.seq)
        t_us = self._t(b.t_us)
        self._count_losses(seq, b.dropped)
        t_host, arrival = self._host_times(t_us / 1e6, t_arrival)
        cal = b.raw.astype(np.float32)
        ids = b.baseline_id
        missing: set[int] = set()
        applied = (b.flags & Flag.BASELINE_APPLIED) != 0
        for bid in (int(ids[0]),) if ids.min() == ids.max() else np.unique(ids).tolist():
            base = self.baselines.get(bid)
            if base is None:
                missing.add(bid)
                base = self.current  # the newest known one is the best guess until it arrives
            if base is None:
                continue
            sel = (ids == bid) & applied
            cal[sel] -= base.mean[None, :]
        frames = Frames(seq, t_us, t_host, arrival, b.flags, ids, b.raw, cal, self.grid_shape)
        return frames, missing
