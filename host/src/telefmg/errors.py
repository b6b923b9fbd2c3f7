"""One exception family with codes the CLI prints: `telefmg: error E<code> <name>: <message>`."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["ErrorCode", "TeleFMGError"]


class ErrorCode(IntEnum):
    PORT_NOT_FOUND = 10
    PORT_BUSY = 11
    TIMEOUT = 20
    PROTOCOL_VERSION = 30
    DEVICE_KIND = 31
    NAK = 40
    BASELINE_REFUSED = 41
    RATE_REFUSED = 42
    DISCONNECTED = 50
    STREAM_FAILED = 51
    FILE_EXISTS = 60
    BAD_FILE = 61
    BAD_ARGUMENT = 70
    MODEL_MISMATCH = 80
    SIM_UNAVAILABLE = 90
    MISSING_EXTRA = 91


class TeleFMGError(Exception):
    def __init__(self, code: ErrorCode, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message

    def __str__(self) -> str:
        return f"E{int(self.code)} {self.code.name.lower()}: {self.message}"

    def __reduce__(self) -> tuple[type[TeleFMGError], tuple[ErrorCode, str]]:
        # picklable, so an error in a worker process reaches the caller intact
        return (type(self), (self.code, self.message))
