"""Vectorised decoding of many DATA frames at once: COBS, CRC and fields in numpy.

Frames of the common encoded length for a channel count are stacked into a 2-D array and decoded
column-wise; anything else falls back to the scalar codec, so the result is the same either way.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import cast

import numpy as np

from .framing import CRC_TABLE, FrameStatus, classify
from .messages import Message, ProtocolError, decode, field_offsets
from .wire import MsgType

__all__ = ["DataBatch", "split_frames", "decode_data_frames", "data_encoded_len"]

_CRC = np.array(CRC_TABLE, dtype=np.uint16)


def _crc16_word_table() -> np.ndarray:
    # The register is 16 bits wide, so two bytes at once: crc' = T16[crc ^ (b0 << 8 | b1)],
    # where T16[x] is x shifted through 16 zero bits.
    x = np.arange(65536, dtype=np.uint32)
    for _ in range(2):
        x = ((x << 8) & 0xFFFF) ^ _CRC[(x >> 8) & 0xFF]
    return x.astype(np.uint16)


_CRC16 = _crc16_word_table()


DATA_FIELDS = field_offsets(MsgType.DATA)  # name -> (offset, struct code), from the layout table
RAW_AT = DATA_FIELDS["raw"][0]  # where the counts start; the channel count n is the byte before
N_AT = DATA_FIELDS["n"][0]
if N_AT != RAW_AT - 1:  # the fast path reads n from the byte before the counts
    raise ImportError("DATA layout changed: n must sit just before raw")


def data_encoded_len(n_channels: int) -> int:
    payload = RAW_AT + 2 * n_channels + 2  # + CRC
    return payload + payload // 254 + 1


@dataclass
class DataBatch:
    seq: np.ndarray  # (N,) uint32
    t_us: np.ndarray  # (N,) uint32
    flags: np.ndarray  # (N,) uint8
    baseline_id: np.ndarray  # (N,) uint16
    dropped: np.ndarray  # (N,) uint16
    raw: np.ndarray  # (N, n) uint16

    def __len__(self) -> int:
        return len(self.seq)

    @classmethod
    def empty(cls, n: int) -> DataBatch:
        z = np.zeros(0)
        return cls(
            z.astype(np.uint32),
            z.astype(np.uint32),
            z.astype(np.uint8),
            z.astype(np.uint16),
            z.astype(np.uint16),
            np.zeros((0, n), np.uint16),
        )


def split_frames(buf: bytes | bytearray | memoryview) -> tuple[np.ndarray, np.ndarray, int]:
    """Start and end offsets of complete COBS blocks in buf, and the offset where the tail begins."""
    arr = np.frombuffer(buf, dtype=np.uint8)
    ends = np.flatnonzero(arr == 0)
    if len(ends) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), 0
    starts = np.concatenate([[0], ends[:-1] + 1])
    keep = ends > starts
    return starts[keep], ends[keep], int(ends[-1] + 1)


def _cobs_decode_rows(enc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """enc (N, L) COBS blocks of length L < 255 -> (decoded (N, L-1), ok mask)."""
    n, length = enc.shape
    out = enc[:, 1:].copy()
    pos = np.zeros(n, np.int64)
    ok = np.ones(n, bool)
    rows = np.arange(n)
    active = np.ones(n, bool)
    while active.any():
        code = enc[rows[active], pos[active]].astype(np.int64)
        bad = code == 0
        if bad.any():
            ok[rows[active][bad]] = False
        nxt = pos[active] + code
        idx = rows[active]
        over = nxt > length
        ok[idx[over]] = False
        inside = (nxt < length) & ~over & ~bad
        out[idx[inside], nxt[inside] - 1] = 0
        pos[idx] = nxt
        active[idx[~inside]] = False
    return out, ok


def _crc_rows(data: np.ndarray) -> np.ndarray:
    crc = np.full(data.shape[0], 0xFFFF, np.uint16)
    pairs = data.shape[1] // 2
    words = (data[:, 0 : 2 * pairs : 2].astype(np.uint16) << np.uint16(8)) | data[:, 1 : 2 * pairs : 2]
    for col in range(pairs):
        crc = _CRC16[crc ^ words[:, col]]
    if data.shape[1] % 2:
        crc = (crc << np.uint16(8)) ^ _CRC[(crc >> np.uint16(8)) ^ data[:, -1]]
    return crc


def decode_data_frames(buf: bytes | bytearray, n_channels: int) -> tuple[DataBatch, list[Message], int, int]:
    """Decode every complete frame in buf.

    Returns (batch of DATA frames in stream order, list of other decoded Messages, count of corrupt
    frames, offset of the unconsumed tail).
    """
    starts, ends, tail = split_frames(buf)
    if len(starts) < SMALL_BATCH:
        return _decode_few(bytes(buf[:tail]), starts, ends, n_channels) + (tail,)
    arr = np.frombuffer(buf, dtype=np.uint8)
    length = data_encoded_len(n_channels)
    lens = ends - starts
    fast = lens == length
    good_rows: list[np.ndarray] = []
    order_fast = np.flatnonzero(fast)
    corrupt = 0
    if len(order_fast):
        windows = np.lib.stride_tricks.sliding_window_view(arr, length)
        dec, ok = _cobs_decode_rows(windows[starts[order_fast]])
        body = dec[:, :-2]
        crc_ok = _crc_rows(body) == (dec[:, -2].astype(np.uint16) | (dec[:, -1].astype(np.uint16) << 8))
        is_data = (body[:, 0] == MsgType.DATA) & (body[:, N_AT] == n_channels)
        good = ok & crc_ok & is_data
        corrupt += int((~(ok & crc_ok)).sum())
        good_rows.append(body[good])
        # Valid frames of this length that are not DATA go the scalar way.
        fast[order_fast[ok & crc_ok & ~is_data]] = False
    # Everything else (replies, logs, corrupt or odd-length frames) through the scalar decoder.
    slow = ~fast
    slow_batch, others, slow_corrupt = _decode_few(bytes(buf[:tail]), starts[slow], ends[slow], n_channels)
    corrupt += slow_corrupt
    batch = _fields(np.ascontiguousarray(good_rows[0]), n_channels) if good_rows else DataBatch.empty(n_channels)
    if len(slow_batch):  # DATA the fast path could not take: merge back in sequence order
        keys = ("seq", "t_us", "flags", "baseline_id", "dropped", "raw")
        merged = [np.concatenate([getattr(batch, k), getattr(slow_batch, k)]) for k in keys]
        order = np.argsort(merged[0], kind="stable")
        batch = DataBatch(*(m[order] for m in merged))
    return batch, others, corrupt, tail


SMALL_BATCH = 8  # below this many frames numpy's fixed costs exceed a plain loop


def _decode_few(
    buf: bytes, starts: np.ndarray, ends: np.ndarray, n_channels: int
) -> tuple[DataBatch, list[Message], int]:
    rows, others, corrupt = [], [], 0
    for a, b in zip(starts.tolist(), ends.tolist()):
        status, payload = classify(buf[a:b])
        if status is not FrameStatus.FRAME:
            corrupt += 1
            continue
        if payload[0] == MsgType.DATA and len(payload) == RAW_AT + 2 * n_channels and payload[N_AT] == n_channels:
            rows.append(payload)
            continue
        try:
            others.append(decode(payload))
        except ProtocolError:
            corrupt += 1
    if not rows:
        return DataBatch.empty(n_channels), others, corrupt
    return _fields(np.frombuffer(b"".join(rows), np.uint8).reshape(len(rows), -1), n_channels), others, corrupt


def _column(rows: np.ndarray, name: str) -> np.ndarray:
    at, code = DATA_FIELDS[name]
    size = struct.calcsize(code)
    return cast(np.ndarray, rows[:, at : at + size].copy().view(f"<u{size}").ravel())


def _fields(rows: np.ndarray, n: int) -> DataBatch:
    if len(rows) == 0:
        return DataBatch.empty(n)
    raw = rows[:, RAW_AT : RAW_AT + 2 * n].copy().view("<u2").reshape(len(rows), n)
    return DataBatch(
        _column(rows, "seq").astype(np.uint32),
        _column(rows, "t_us").astype(np.uint32),
        _column(rows, "flags").astype(np.uint8),
        _column(rows, "baseline_id").astype(np.uint16),
        _column(rows, "dropped").astype(np.uint16),
        raw.astype(np.uint16),
    )
