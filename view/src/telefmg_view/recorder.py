"""A recording started from the page: the band's frames written by a thread of its own (the reader
thread only queues them), stopped at a size cap. Each one ends as a line of the page's recordings
list: its file, how long, how many frames, and the frames the link lost or the band dropped meanwhile."""

from __future__ import annotations

import os
import queue
import threading
import time

from telefmg import Device, Frames
from telefmg.recording.writer import RecordingWriter

__all__ = ["Recording"]


class Recording:
    def __init__(self, path: str, band: Device, max_bytes: int) -> None:
        info = band.info
        self.path, self.max_bytes = path, max_bytes
        self.writer = RecordingWriter(path, band_info=info.as_dict(), rate_hz=band.rate_hz or 0)
        b = band.baseline
        if b.valid:
            self.writer.write_baseline(b.id, b.mean, b.spread)
        per_frame = 4 * len(info.sensors) * 3 + 32  # raw, calibrated and their timing, as stored (a bound)
        self.max_frames = max(1, max_bytes // per_frame)
        self.frames, self.stopped_why = 0, ""
        self.band, self.started = band, time.time()
        self._losses_at_start = self._losses()
        self.queue: queue.Queue[Frames | None] = queue.Queue()
        self.thread = threading.Thread(target=self._write_loop, daemon=True, name="view-rec")
        self.thread.start()

    def _losses(self) -> int:
        st = self.band.stats
        return st.frames_lost + st.device_dropped

    def put(self, frames: Frames) -> None:
        self.queue.put(frames)

    def _write_loop(self) -> None:
        while (frames := self.queue.get()) is not None:
            if self.frames >= self.max_frames:
                continue  # at the cap (to within one batch): close() keeps what it holds
            self.writer.write_frames("band", frames)
            self.frames += len(frames)
            if self.frames >= self.max_frames:
                self.stopped_why = f"stopped at the size cap ({self.max_bytes >> 20} MB, --max-recording-mb)"

    def close(self) -> dict:
        self.queue.put(None)
        self.thread.join()
        self.writer.close()
        return {
            "ok": True,
            "path": self.path,
            "name": os.path.basename(self.path),
            "frames": self.frames,
            "duration_s": round(time.time() - self.started, 1),
            "lost": self._losses() - self._losses_at_start,
            "bytes": os.path.getsize(self.path),
            "note": self.stopped_why,
        }
