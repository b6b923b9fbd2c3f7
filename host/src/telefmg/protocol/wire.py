"""Wire constants of protocol/PROTOCOL.md. firmware/core/wire.hpp is the source; tests/host/test_wire_sync.py
checks every constant and enum member here against it, both ways."""

from __future__ import annotations

from enum import IntEnum, IntFlag

__all__ = [
    "PROTOCOL_VERSION",
    "MAX_CHANNELS",
    "MAX_PAYLOAD",
    "MAX_LOG_TEXT",
    "MsgType",
    "NakCode",
    "Flag",
    "DeviceKind",
    "LinkKind",
    "LogLevel",
    "NO_BANK",
    "ADC_MAX",
    "LINK_BUDGET_PERCENT",
    "SUPPORTED_PROTOCOL_VERSIONS",
    "DATA_COMPATIBLE_VERSIONS",
    "Output",
    "MAX_MODEL_CHUNK",
    "MAX_ANGLES",
    "BAND_GRID_ROWS",
    "BAND_GRID_COLS",
    "BAND_CHANNELS",
    "GLOVE_GRID_ROWS",
    "GLOVE_GRID_COLS",
    "GLOVE_CHANNELS",
    "BAND_GRID",
    "GLOVE_GRID",
]

PROTOCOL_VERSION = 3
SUPPORTED_PROTOCOL_VERSIONS = (2, 3)  # a v2 band streams and takes models; only DIAG needs v3
# Versions whose DATA frames read the same: a model recorded or trained against any of them fits.
DATA_COMPATIBLE_VERSIONS = (1, 2, 3)
MAX_MODEL_CHUNK = 240
MAX_ANGLES = 16
MAX_CHANNELS = 64  # a board has at most this many (the band 28; a replayed grid up to 8 x 8)
MAX_PAYLOAD = 656  # a 64-channel DIAG; boards of up to 28 channels never send over 250
MAX_LOG_TEXT = 200
NO_BANK = 0xFF
ADC_MAX = 4095
LINK_BUDGET_PERCENT = 90
BAND_GRID_ROWS = 4
BAND_GRID_COLS = 7
BAND_CHANNELS = 28
GLOVE_GRID_ROWS = 2
GLOVE_GRID_COLS = 5
GLOVE_CHANNELS = 10
BAND_GRID = (BAND_GRID_ROWS, BAND_GRID_COLS)  # a frame as the models read it
GLOVE_GRID = (GLOVE_GRID_ROWS, GLOVE_GRID_COLS)


class MsgType(IntEnum):
    PING = 0x01
    GET_INFO = 0x02
    START = 0x03
    STOP = 0x04
    CAPTURE_BASELINE = 0x05
    GET_BASELINE = 0x06
    CLEAR_BASELINE = 0x07
    SET_SETTLE_US = 0x08
    GET_STATS = 0x09
    RESET_STATS = 0x0A
    MODEL_BEGIN = 0x0B
    MODEL_CHUNK = 0x0C
    MODEL_COMMIT = 0x0D
    SET_OUTPUT = 0x0E
    RUN_DIAG = 0x0F
    DATA = 0x81
    INFO = 0x82
    BASELINE = 0x83
    ACK = 0x84
    NAK = 0x85
    LOG = 0x86
    STATS = 0x87
    ANGLES = 0x88
    DIAG = 0x89


class NakCode(IntEnum):
    UNKNOWN_TYPE = 1
    BAD_LENGTH = 2
    OUT_OF_RANGE = 3
    RATE_EXCEEDS_LINK = 4
    BASELINE_MOVED = 5
    BUSY = 6
    BAD_CRC = 7
    FRAME_TOO_LONG = 8
    STORAGE_FAILED = 9
    BAD_FRAMING = 10
    MODEL_TOO_LARGE = 11
    MODEL_REJECTED = 12
    MODEL_MISMATCH = 13
    NO_MODEL = 14


class Output(IntFlag):
    """SET_OUTPUT bits: what a streaming band sends each frame."""

    DATA = 1 << 0
    ANGLES = 1 << 1


class Flag(IntFlag):
    OVERFLOW = 1 << 0
    SATURATED = 1 << 1
    BASELINE_APPLIED = 1 << 2
    SCAN_OVERRUN = 1 << 3
    CAPTURING = 1 << 4


class DeviceKind(IntEnum):
    BAND = 1
    GLOVE = 2


class LinkKind(IntEnum):
    USB = 1
    BLUETOOTH = 2
    UART = 3


class LogLevel(IntEnum):
    DEBUG = 0
    INFO = 1
    WARN = 2
    ERROR = 3
