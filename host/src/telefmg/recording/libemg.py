"""LibEMG (optional: pip install 'telefmg[libemg]'): the band as a LibEMG streamer, and a recording as
LibEMG's offline data.

`telefmg_streamer(port)` is a streamer in LibEMG's own form, like its `myo_streamer`: a process that
writes the band's frames into LibEMG shared-memory items and returns them, so that
`libemg.data_handler.OnlineDataHandler(items)` reads the band, emulated or real. LibEMG calls its
first modality "emg": the band's calibrated pressures (raw minus the relaxed baseline, one column a
sensor in the INFO's channel order) go there, the newest frame in row 0, and "emg_count" counts them.

`offline_data_handler(recording)` hands a recording (`telefmg record`, `sim-dataset` or `import`) to
LibEMG's offline pipeline: one entry of `data` a session, with `labels` (frames, labels), `sessions`
and `subjects` as its extra attributes, for `parse_windows`."""

from __future__ import annotations

import multiprocessing as mp
import sys
from pathlib import Path
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["telefmg_streamer", "offline_data_handler", "TeleFMGStreamer", "BUFFER_FRAMES", "libemg_module"]

BUFFER_FRAMES = 1000  # frames LibEMG keeps: 25 s at the band's 40 Hz (its Myo streamer keeps 5 s)
# the streamer starts clean (spawn, not fork): the caller's serial ports, reader threads and locks
# do not survive a fork, and LibEMG's own processes fork from the caller beside it
_CONTEXT = mp.get_context("spawn")
READY_S = 60.0  # the band's handshake (and, for sim://, the emulator's start) before the streamer gives up
LOCK_S, STOP_S = 1.0, 10.0


def libemg_module() -> Any:
    try:
        import libemg
    except ImportError:
        raise TeleFMGError(ErrorCode.MISSING_EXTRA, "LibEMG is not installed: pip install 'telefmg[libemg]'") from None
    return libemg


class TeleFMGStreamer(_CONTEXT.Process):  # type: ignore[name-defined,misc]
    """The band's frames into LibEMG's shared memory, as LibEMG's own streamers do (a daemon process
    with `stop()`). `max_frames` ends the writing (not the memory) after that many frames."""

    def __init__(
        self,
        port: str,
        shared_memory_items: list[list[Any]],
        rate_hz: int | None,
        baseline: bool,
        max_frames: int | None,
        ready: Any,
    ) -> None:
        super().__init__(daemon=True)
        self.port, self.items, self.rate_hz = port, shared_memory_items, rate_hz
        self.baseline, self.max_frames, self.ready = baseline, max_frames, ready
        self.signal = _CONTEXT.Event()
        self.lock_lost = False

    def run(self) -> None:
        from libemg.shared_memory_manager import SharedMemoryManager

        from telefmg.driver import open as open_device

        smm = SharedMemoryManager()
        for item in self.items:
            smm.create_variable(*item)
        tag = self.items[0][0]
        try:
            with open_device(self.port) as band:
                width = self.items[0][1][1]
                if band.info.n != width:
                    raise TeleFMGError(
                        ErrorCode.BAD_ARGUMENT, f"the band has {band.info.n} channels, the shared memory {width}"
                    )
                band.start(self.rate_hz)
                if self.baseline:
                    band.capture_baseline()
                self.ready.send("")
                self._write(band, smm, tag)
        except Exception as e:  # before streaming, the parent raises it; after, it is said here
            why = str(e) or type(e).__name__
            self.ready.send(why)
            print(f"telefmg streamer: stopped: {why}", file=sys.stderr, flush=True)
            self.signal.wait()  # the memory stays until stop(): readers see the count stop, not vanish
        finally:
            smm.cleanup()

    def _write(self, band: Any, smm: Any, tag: str) -> None:
        left = self.max_frames
        while not self.signal.is_set():
            frames = band.read(1 if left is None else min(left, 64), timeout=0.2)
            if len(frames) == 0:
                continue
            values = frames.calibrated.astype(np.float64)[: left if left is not None else None]
            newest_first, n = values[::-1], len(values)
            if not self._modify(smm, tag, lambda x, new=newest_first: np.vstack((new, x))[: x.shape[0], :]):
                continue
            self._modify(smm, f"{tag}_count", lambda x, n=n: x + n)
            if left is not None:
                left -= n
                if left <= 0:
                    self.signal.wait()

    def _modify(self, smm: Any, tag: str, fn: Any) -> bool:
        """LibEMG's modify_variable, but giving up on a lock a reader took to its grave: LibEMG stops
        its online models with terminate(), which can leave the lock taken for good."""
        var = smm.variables[tag]
        if not var["lock"].acquire(timeout=LOCK_S):
            if not self.lock_lost:
                print(f"telefmg streamer: {tag}'s lock is held (a reader killed while reading?)", file=sys.stderr)
            self.lock_lost = True
            return False
        try:
            var["data"][:] = fn(var["data"])
        finally:
            var["lock"].release()
        return True

    def stop(self) -> None:
        self.signal.set()
        self.join(STOP_S)
        if self.is_alive():  # blocked where it cannot see the signal: end it as LibEMG ends its own
            self.terminate()
            self.join()


def telefmg_streamer(
    port: str = "sim://",
    shared_memory_items: list[list[Any]] | None = None,
    rate_hz: int | None = None,
    baseline: bool = True,
    max_frames: int | None = None,
) -> tuple[TeleFMGStreamer, list[list[Any]]]:
    """The streamer for the TeleFMG band (any port `telefmg.open` takes), in LibEMG's form.

    shared_memory_items: ["tag", (frames, channels), dtype] items, LibEMG's format (default: "emg"
    (1000, 28) and "emg_count"); baseline: ask the wearer to relax while the band captures one first.
    Returns the started streamer and the items with their locks, for OnlineDataHandler(items)."""
    libemg_module()
    if shared_memory_items is None:
        shared_memory_items = [["emg", (BUFFER_FRAMES, 28), np.double], ["emg_count", (1, 1), np.int32]]
    items = [list(item) for item in shared_memory_items]
    for item in items:
        if len(item) == 3:
            item.append(_CONTEXT.Lock())
    receive, send = _CONTEXT.Pipe(duplex=False)
    streamer = TeleFMGStreamer(port, items, rate_hz, baseline, max_frames, send)
    streamer.start()
    if not receive.poll(READY_S):
        streamer.terminate()
        streamer.join()
        raise TeleFMGError(ErrorCode.TIMEOUT, f"the band at {port} did not start streaming within {READY_S:.0f} s")
    failed = receive.recv()
    if failed:
        streamer.stop()
        raise TeleFMGError(ErrorCode.STREAM_FAILED, f"the LibEMG streamer stopped: {failed}")
    return streamer, items


def offline_data_handler(path: str | Path, values: str = "calibrated") -> Any:
    """A recording as a LibEMG OfflineDataHandler: `data` one (frames, channels) array a session (the
    labelled frames past the session's first baseline; an import's frames as imported), and the extra
    attributes labels (frames, labels: glove angles in degrees or an import's own), sessions and
    subjects (the index of the session's user among the file's users, sorted)."""
    libemg = libemg_module()
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    if values not in ("calibrated", "raw"):
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"values {values!r}: give calibrated or raw")
    odh = libemg.data_handler.OfflineDataHandler()
    parts = []
    with open_recording(path) as f:
        for name in list_sessions(f):
            s = load_session(f, name)
            key = "values" if "values" in s else "angles"
            if key not in s:
                continue
            keep = np.isfinite(s[key]).all(1) & ("values" in s or (s["flags"] & 0x04) != 0)
            if keep.sum():
                parts.append((s["user"].get("name", ""), s[values][keep], s[key][keep]))
    if not parts:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{path}: no labelled sessions for LibEMG")
    users = sorted({u for u, _, _ in parts})
    odh.data = [x.astype(np.float64) for _, x, _ in parts]
    odh.labels = [y.astype(np.float64) for _, _, y in parts]
    odh.sessions = [np.full((len(x), 1), i) for i, (_, x, _) in enumerate(parts)]
    odh.subjects = [np.full((len(x), 1), users.index(u)) for u, x, _ in parts]
    odh.extra_attributes = ["labels", "sessions", "subjects"]
    return odh
