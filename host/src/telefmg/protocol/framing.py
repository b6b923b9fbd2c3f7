"""CRC-16/CCITT-FALSE, COBS, and a byte-stream frame splitter (same rules as firmware/core/cobs.cpp)."""

from __future__ import annotations

import binascii
from collections.abc import Iterator
from enum import Enum

from .wire import MAX_PAYLOAD

__all__ = ["crc16", "cobs_encode", "cobs_decode", "frame", "unframe", "FrameStatus", "FrameSplitter", "FramingError"]

MAX_ENCODED = MAX_PAYLOAD + MAX_PAYLOAD // 254 + 1


def _make_table() -> list[int]:
    table = []
    for byte in range(256):
        crc = byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) if crc & 0x8000 else (crc << 1)
        table.append(crc & 0xFFFF)
    return table


CRC_TABLE = _make_table()


def crc16(data: bytes, crc: int = 0xFFFF) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, xorout 0).

    binascii.crc_hqx is this CRC (non-reflected 0x1021) with the initial value as its argument."""
    return binascii.crc_hqx(data, crc)


class FramingError(ValueError):
    """A frame that is not valid COBS, too short, too long, or fails its CRC."""


def cobs_encode(data: bytes) -> bytes:
    out = bytearray()
    block = bytearray()
    for b in data:
        if b == 0:
            out.append(len(block) + 1)
            out += block
            block.clear()
        else:
            block.append(b)
            if len(block) == 254:
                out.append(255)
                out += block
                block.clear()
    out.append(len(block) + 1)
    out += block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes:
    out = bytearray()
    i, n = 0, len(data)
    while i < n:
        code = data[i]
        end = i + code
        if code == 0 or end > n or 0 in data[i + 1 : end]:
            raise FramingError("malformed COBS block")
        out += data[i + 1 : end]
        i = end
        if code != 0xFF and i < n:
            out.append(0)
    return bytes(out)


def frame(payload: bytes) -> bytes:
    """`type | body` -> COBS(`type | body | crc16 LE`) + 0x00."""
    crc = crc16(payload)
    return cobs_encode(payload + bytes((crc & 0xFF, crc >> 8))) + b"\x00"


def unframe(encoded: bytes) -> bytes:
    """One COBS block (no delimiter) -> checked `type | body`. Raises FramingError."""
    if len(encoded) > MAX_ENCODED:
        raise FramingError("frame too long")
    payload = cobs_decode(encoded)
    if len(payload) < 3:
        raise FramingError("frame too short")
    body, got = payload[:-2], payload[-2] | (payload[-1] << 8)
    if crc16(body) != got:
        raise FramingError("bad CRC")
    return body


class FrameStatus(Enum):
    FRAME = "frame"
    BAD_CRC = "bad_crc"
    TOO_SHORT = "too_short"
    TOO_LONG = "too_long"
    BAD_COBS = "bad_cobs"


class FrameSplitter:
    """Feed arbitrary chunks; yields (status, payload). A bad frame costs only itself."""

    def __init__(self) -> None:
        self._buf = bytearray()

    def feed(self, data: bytes) -> Iterator[tuple[FrameStatus, bytes]]:
        self._buf += data
        start = 0
        while True:
            end = self._buf.find(0, start)
            if end < 0:
                break
            block = bytes(self._buf[start:end])
            start = end + 1
            if block:
                yield classify(block)
        del self._buf[:start]
        if len(self._buf) > 4 * MAX_ENCODED:  # no delimiter for ages: garbage, keep only the tail
            del self._buf[: -MAX_ENCODED - 1]


def classify(block: bytes) -> tuple[FrameStatus, bytes]:
    if len(block) > MAX_ENCODED:
        return FrameStatus.TOO_LONG, b""
    try:
        payload = cobs_decode(block)
    except FramingError:
        return FrameStatus.BAD_COBS, b""
    if len(payload) < 3:
        return FrameStatus.TOO_SHORT, b""
    body, got = payload[:-2], payload[-2] | (payload[-1] << 8)
    if crc16(body) != got:
        return FrameStatus.BAD_CRC, b""
    return FrameStatus.FRAME, body
