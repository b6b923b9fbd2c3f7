"""The FMG band: a Device that can also hold a model of its own (protocol v2), take it over the wire, and
stream the joint angles it computes (ANGLES) instead of, or beside, its frames (DATA)."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import MsgType, NakCode, Output

from .band_model import AngleFrames, AngleStream, upload_blob
from .device import Device
from .info import RELAXED_MAX_SPREAD

__all__ = ["Band", "read_blob", "WARMUP_FRAMES"]

WARMUP_FRAMES = 60  # the paper's window: the band's first outputs of a stream rest on zero history


def read_blob(path: str | Path) -> bytes:
    """A model blob's bytes (telefmg export --on-device), refused here with the reason before anything
    is sent."""
    from telefmg.protocol.model_blob import BlobError, parse_blob

    f = Path(path)
    if not f.is_file():
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{f}: no such file (make one with telefmg export --on-device)")
    data = f.read_bytes()
    try:
        parse_blob(data)
    except BlobError as e:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{f}: {e}") from None
    return data


class Band(Device):
    """The 28-sensor FMG band."""

    def upload_model(self, blob: bytes, progress: Callable[[int, int], None] | None = None) -> int:
        """Send and commit a model blob (telefmg export --on-device); returns its id. Refusals raise, named."""
        model_id = upload_blob(self.channel, blob, progress)
        self._refresh_info()
        self._reader.restore.blob, self._reader.restore.model_id = bytes(blob), model_id  # for a reconnect
        return model_id

    def diagnose(self, reads: int = 32, timeout: float = 10.0) -> dict[str, Any]:
        """DIAG (protocol v3): every input read with no person involved, while stopped; the reply's fields."""
        if self.info.protocol_version < 3:
            raise TeleFMGError(
                ErrorCode.PROTOCOL_VERSION,
                f"the band speaks protocol v{self.info.protocol_version}; its self-test (DIAG) needs v3: "
                "flash the current firmware (make flash)",
            )
        if self.rate_hz:
            self.stop()
        reply = self.channel.request(MsgType.RUN_DIAG, {"reads": reads}, reply=MsgType.DIAG, timeout=timeout)
        return dict(reply.fields)

    def set_output(self, *, data: bool = True, angles: bool = False) -> None:
        """What a stream carries from the next START: DATA frames, the band's ANGLES, or both."""
        bits = (Output.DATA if data else 0) | (Output.ANGLES if angles else 0)
        self.channel.request(MsgType.SET_OUTPUT, {"output": int(bits)})
        self._refresh_info()

    def read_angles(self, n: int, timeout: float | None = None) -> AngleFrames:
        """Block until n ANGLES frames arrived (or timeout); up to n, oldest first, in degrees."""
        return self._reader.angles.read(n, timeout, self.raise_if_failed)

    @property
    def angle_stream(self) -> AngleStream:
        return self._reader.angles

    def start_angles(self, rate: int | None = None, data: bool = False) -> int:
        """Start streaming ANGLES (and DATA with data=True) at `rate`, or at the model's own rate when
        none is given (the band's NAK names it). Returns the rate."""
        if not self.info.model_id:
            raise TeleFMGError(
                ErrorCode.BAD_ARGUMENT,
                "the band has no model of its own: telefmg upload-model --port PORT --model MODEL.fmgm "
                "(from telefmg export --on-device), or run without --on-device",
            )
        if self.rate_hz:  # the output changes only while stopped (the page's start while streaming)
            self.stop()
        self.set_output(data=data, angles=True)
        try:
            return self.start(rate or self.info.rate_default)
        except TeleFMGError as e:
            nak = getattr(e, "nak", None)
            if rate or nak is None or nak["code"] != NakCode.MODEL_MISMATCH or nak["detail"] >> 24 != 2:
                raise
            return self.start(nak["detail"] & 0xFFFFFF)  # the model's own rate

    def drop_waiting_angles(self) -> int:
        """Drops the ANGLES that came in meanwhile (during a baseline: computed before it, and old by
        now), so the first one handed on is fresh; resets the loss count to the stream from here."""
        dropped = len(self.read_angles(10**9, timeout=0))
        self.angle_stream.lost = 0
        return dropped

    def stream_angles(
        self,
        on_frame: Callable[[AngleFrames, int], None],
        on_idle: Callable[[], None] | None = None,
        duration: float | None = None,
        count: int | None = None,
    ) -> int:
        """The band's ANGLES as they come, one at a time (no batching delay), into on_frame(frames, i);
        on_idle() when a second passes with none; for `duration` seconds or `count` frames (default:
        until interrupted). Returns how many were handed on."""
        end = None if duration is None else time.monotonic() + duration
        shown = 0
        while (end is None or time.monotonic() < end) and (count is None or shown < count):
            wait = 1.0 if end is None else max(0.0, min(1.0, end - time.monotonic()))
            batch = self.read_angles(1, timeout=wait)
            if len(batch) == 0 and on_idle is not None:
                on_idle()
            for i in range(len(batch)):
                on_frame(batch, i)
                shown += 1
        return shown

    def run_angles(
        self,
        on_frame: Callable[[AngleFrames, int], None],
        *,
        rate: int | None = None,
        baseline_frames: int = 0,
        max_spread: int = RELAXED_MAX_SPREAD,
        duration: float | None = None,
        count: int | None = None,
        on_idle: Callable[[], None] | None = None,
    ) -> int:
        """start_angles, a relaxed baseline first when baseline_frames > 0 (the wearer told to relax
        by the caller), then stream_angles."""
        self.start_angles(rate)
        if baseline_frames:
            self.capture_baseline(baseline_frames, max_spread)
            self.drop_waiting_angles()
        return self.stream_angles(on_frame, on_idle, duration, count)
