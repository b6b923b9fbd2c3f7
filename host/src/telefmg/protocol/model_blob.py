"""The model blob (.fmgm) the band runs itself: header, payload layout and CRC-32, as the firmware
core's `model_blob.cpp` reads them (protocol/PROTOCOL.md, "Model blob")."""

from __future__ import annotations

import hashlib
import struct
import zlib
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "MAGIC",
    "VERSION",
    "HEADER_BYTES",
    "BLOB_ERRORS",
    "BlobError",
    "BlobShape",
    "pack_blob",
    "parse_blob",
    "payload_layout",
]

MAGIC = b"FMGM"
VERSION = 1
HEADER_BYTES = 64
_HEAD = struct.Struct("<4sHHIIIBBBBHBB8sBB26x")  # 64 bytes
assert _HEAD.size == HEADER_BYTES

# firmware/core/model_blob.hpp BlobError, in order (a NAK MODEL_REJECTED's detail)
BLOB_ERRORS = ("ok", "too_short", "bad_magic", "bad_version", "bad_crc", "misaligned", "bad_shape")
LIMITS = {"inputs": 64, "dilations": 8, "outputs": 16, "conv_channels": 32, "tcn_channels": 256, "kernel": 16}


class BlobError(ValueError):
    """A blob the band would refuse, with the reason."""


@dataclass(frozen=True)
class BlobShape:
    rows: int
    cols: int
    gap_rows: int
    conv_channels: int
    tcn_channels: int
    kernel: int
    dilations: tuple[int, ...]
    outputs: int
    rate_hz: float
    model_id: int = 0
    extra: dict = field(default_factory=dict, compare=False)

    @property
    def inputs(self) -> int:
        return self.rows * self.cols

    @property
    def map_cells(self) -> int:
        return (self.rows + self.gap_rows) * self.cols

    def check(self) -> None:
        bad = []
        if not 0 < self.inputs <= LIMITS["inputs"]:
            bad.append(f"{self.inputs} grid cells (1 to {LIMITS['inputs']})")
        for name in ("conv_channels", "tcn_channels", "kernel", "outputs"):
            lo = 2 if name == "kernel" else 1
            if not lo <= getattr(self, name) <= LIMITS[name]:
                bad.append(f"{name} {getattr(self, name)} ({lo} to {LIMITS[name]})")
        if not 0 < len(self.dilations) <= LIMITS["dilations"] or not all(0 < d < 256 for d in self.dilations):
            bad.append(f"dilations {self.dilations}")
        if self.gap_rows and self.rows % 2:
            bad.append(f"a band gap on {self.rows} rows (needs two equal bands)")
        if bad:
            raise BlobError("the band cannot run this model: " + "; ".join(bad))


def payload_layout(s: BlobShape) -> list[tuple[str, tuple[int, ...]]]:
    """The payload's arrays in order, each float32 little-endian, C order."""
    c, cc, n = s.conv_channels, s.tcn_channels, s.inputs
    rows = s.rows + s.gap_rows
    layout: list[tuple[str, tuple[int, ...]]] = [("in_scale", (n,)), ("in_offset", (n,))]
    for i in range(3):
        layout += [(f"conv{i + 1}.weight", (c, 1 if i == 0 else c, 3, 3)), (f"conv{i + 1}.bias", (c,))]
    layout += [("proj.weight", (cc, c * rows * s.cols)), ("proj.bias", (cc,))]
    for b in range(len(s.dilations)):
        layout += [(f"taps{b}.weight", (cc, s.kernel, cc)), (f"taps{b}.bias", (cc,))]
    layout += [("head.weight", (s.outputs, cc)), ("head.bias", (s.outputs,))]
    return layout


def pack_blob(shape: BlobShape, arrays: dict[str, np.ndarray]) -> bytes:
    """The blob's bytes; the model id is the first 4 bytes of the payload's SHA-256 unless given."""
    shape.check()
    parts = []
    for name, dims in payload_layout(shape):
        a = np.asarray(arrays[name], dtype="<f4")
        if a.shape != dims:
            raise BlobError(f"{name} has shape {a.shape}, the blob's layout needs {dims}")
        if not np.isfinite(a).all():
            raise BlobError(f"{name} holds NaN or infinite values: the model is broken, retrain it")
        parts.append(a.tobytes())
    payload = b"".join(parts)
    model_id = shape.model_id or int.from_bytes(hashlib.sha256(payload).digest()[:4], "little")
    total = HEADER_BYTES + len(payload) + 4
    dil = bytes(shape.dilations) + bytes(8 - len(shape.dilations))
    head = _HEAD.pack(
        MAGIC,
        VERSION,
        HEADER_BYTES,
        total,
        model_id,
        round(shape.rate_hz * 1000),
        shape.rows,
        shape.cols,
        shape.gap_rows,
        shape.conv_channels,
        shape.tcn_channels,
        shape.kernel,
        len(shape.dilations),
        dil,
        shape.outputs,
        0,  # weight type: float32
    )
    body = head + payload
    return body + struct.pack("<I", zlib.crc32(body))


def parse_blob(data: bytes) -> tuple[BlobShape, dict[str, np.ndarray]]:
    """The shape and arrays of a blob, with the checks the band makes (same reasons)."""
    if len(data) < HEADER_BYTES + 4:
        raise BlobError(f"{len(data)} bytes is too short for a model blob (header alone is {HEADER_BYTES})")
    f = _HEAD.unpack_from(data)
    magic, version, header, total, model_id, rate_mhz, rows, cols, gap, c, cc, k, nd, dil, outputs, wtype = f
    if magic != MAGIC:
        raise BlobError(f"not a model blob: starts {magic!r}, not {MAGIC!r} (make one with telefmg export --device)")
    if version != VERSION or header != HEADER_BYTES:
        raise BlobError(f"blob format {version} (header {header} bytes); this version reads {VERSION}")
    if total > len(data):
        raise BlobError(f"blob truncated: header says {total} bytes, the file has {len(data)}")
    (stored,) = struct.unpack_from("<I", data, total - 4)
    if zlib.crc32(data[: total - 4]) != stored:
        raise BlobError("blob CRC-32 does not match: the file is damaged, export it again")
    shape = BlobShape(rows, cols, gap, c, cc, k, tuple(dil[:nd]), outputs, rate_mhz / 1000, model_id)
    shape.check()
    if wtype != 0:
        raise BlobError(f"weight type {wtype}: this version reads float32 (0) only")
    arrays, at = {}, HEADER_BYTES
    for name, dims in payload_layout(shape):
        size = int(np.prod(dims))
        arrays[name] = np.frombuffer(data, "<f4", size, at).reshape(dims)
        at += 4 * size
    if at + 4 != total:
        raise BlobError(f"blob size {total} does not match its shapes ({at + 4} bytes)")
    return shape, arrays
