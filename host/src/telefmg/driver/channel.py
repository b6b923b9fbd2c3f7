"""Commands and their replies over a Link: send, wait for the matching ACK/NAK or reply message,
retry idempotent requests within a bounded budget, and turn a NAK into a TeleFMGError that says why."""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from typing import Any

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import Message, MsgType, encode_frame

from .link import Link
from .naks import nak_error

__all__ = ["CommandChannel"]

# Asking these again changes nothing on the device, so a lost command or reply is simply re-asked.
IDEMPOTENT = {
    MsgType.PING,
    MsgType.GET_INFO,
    MsgType.GET_BASELINE,
    MsgType.GET_STATS,
    MsgType.START,
    MsgType.STOP,
    MsgType.SET_SETTLE_US,
}
RETRIES = 3


class CommandChannel:
    """Thread-safe for one caller; replies arrive through deliver(), from the reader thread or, before
    it runs, from pump() called while waiting."""

    def __init__(self, link: Link, timeout: float = 1.0) -> None:
        self.link, self.timeout = link, timeout
        self._replies: queue.Queue[Message] = queue.Queue()
        self.pump: Callable[[], None] | None = None  # set while nobody else reads the link
        self.reader_error: Callable[[], TeleFMGError | None] = lambda: None  # why no reply can come
        self._lock = threading.Lock()

    def exclusive(self) -> threading.Lock:
        """Hold while sending several commands and collecting their replies yourself (send + wait)."""
        return self._lock

    def deliver(self, m: Message) -> None:
        self._replies.put(m)

    def send(self, msg_type: MsgType, fields: dict[str, Any] | None = None) -> None:
        self.link.write(encode_frame(msg_type, fields))

    def wait(self, pred: Callable[[Message], bool], timeout: float) -> Message:
        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            failed = self.reader_error()
            if failed is not None:  # the reader stopped: no reply will come, say why now
                raise failed
            if left <= 0:
                raise TeleFMGError(
                    ErrorCode.TIMEOUT,
                    f"no reply from the device on {self.link.url} within "
                    f"{timeout:.1f} s; is it a TeleFMG band or glove?",
                )
            try:
                if self.pump is not None:
                    if self._replies.empty():  # replies one read brought in are taken before reading again
                        self.pump()
                    m = self._replies.get_nowait()
                else:
                    m = self._replies.get(timeout=min(left, 0.1))
            except queue.Empty:
                continue
            if pred(m):
                return m  # anything else was a late reply to an earlier attempt: dropped

    def request(
        self,
        msg_type: MsgType,
        fields: dict[str, Any] | None = None,
        reply: MsgType | None = None,
        timeout: float | None = None,
        retries: int | None = None,
    ) -> Message:
        """Send a command; return its reply (the given type, or its ACK). Raises on NAK or timeout."""
        timeout = self.timeout if timeout is None else timeout
        retries = (RETRIES if msg_type in IDEMPOTENT else 0) if retries is None else retries

        def match(m: Message) -> bool:
            if m.type in (MsgType.ACK, MsgType.NAK) and m["cmd_type"] == msg_type:
                return True
            return reply is not None and m.type == reply

        with self._lock:
            for attempt in range(retries + 1):
                self.send(msg_type, fields)
                try:
                    m = self.wait(match, timeout)
                except TeleFMGError:
                    if attempt == retries:
                        raise
                    continue
                if m.type == MsgType.NAK:
                    raise nak_error(msg_type, m)
                return m
        raise AssertionError("unreachable")

    def capture(self, fields: dict[str, Any], timeout: float, previous_id: int | None = None) -> Message:
        """CAPTURE_BASELINE: not repeated (it would restart the capture); a lost BASELINE reply is
        fetched with GET_BASELINE, which is safe to ask again."""

        def match(m: Message) -> bool:
            return m.type == MsgType.BASELINE or (m.type == MsgType.NAK and m["cmd_type"] == MsgType.CAPTURE_BASELINE)

        with self._lock:
            self.send(MsgType.CAPTURE_BASELINE, fields)
            try:
                m = self.wait(match, timeout)
            except TeleFMGError:
                m = None
        if m is None:
            m = self.request(MsgType.GET_BASELINE, reply=MsgType.BASELINE)
            if not m["valid"] or m["id"] == previous_id:
                raise TeleFMGError(
                    ErrorCode.TIMEOUT,
                    f"the baseline capture on {self.link.url} did not finish "
                    f"within {timeout:.1f} s; is the band streaming?",
                )
            return m
        if m.type == MsgType.NAK:
            raise nak_error(MsgType.CAPTURE_BASELINE, m)
        return m
