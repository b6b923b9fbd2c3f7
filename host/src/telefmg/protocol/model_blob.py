"""The model blob (.fmgm) the band runs itself: header, payload layout and CRC-32, as the firmware
core's `model_blob.cpp` reads them (protocol/PROTOCOL.md, "Model blob"). Weights float32, or the
projection and the dilated taps int8 with a float scale per output row."""

from __future__ import annotations

import hashlib
import struct
import zlib
from dataclasses import dataclass, field
from typing import Any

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
    "WEIGHT_TYPES",
    "with_rate",
]

MAGIC = b"FMGM"
VERSION = 1
HEADER_BYTES = 64
_HEAD = struct.Struct("<4sHHIIIBBBBHBB8sBB26x")  # 64 bytes
assert _HEAD.size == HEADER_BYTES

# firmware/core/model_blob.hpp BlobError, in order (a NAK MODEL_REJECTED's detail)
BLOB_ERRORS = ("ok", "too_short", "bad_magic", "bad_version", "bad_crc", "misaligned", "bad_shape")
WEIGHT_TYPES = ("float32", "int8")  # the header's weight type byte, in order
QUANTIZED = ("proj.weight",)  # and every taps{b}.weight: int8 in an int8 blob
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
    weight_type: str = "float32"
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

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
        if self.weight_type not in WEIGHT_TYPES:
            bad.append(f"weight type {self.weight_type!r} (one of {', '.join(WEIGHT_TYPES)})")
        elif self.weight_type == "int8" and (self.tcn_channels % 4 or self.conv_channels * self.map_cells % 4):
            bad.append("int8 weights with a layer of inputs not a multiple of 4 (export it as float32)")
        if bad:
            raise BlobError("the band cannot run this model: " + "; ".join(bad))


def is_quantized(name: str, s: BlobShape) -> bool:
    return s.weight_type == "int8" and (name in QUANTIZED or (name.startswith("taps") and name.endswith(".weight")))


def payload_layout(s: BlobShape) -> list[tuple[str, tuple[int, ...]]]:
    """The payload's arrays in order, C order, little-endian: float32, except in an int8 blob the
    projection's and taps' weights (int8), each followed by its NAME.scale (float32, one per row)."""
    c, cc, n = s.conv_channels, s.tcn_channels, s.inputs
    rows = s.rows + s.gap_rows
    layout: list[tuple[str, tuple[int, ...]]] = [("in_scale", (n,)), ("in_offset", (n,))]
    for i in range(3):
        layout += [(f"conv{i + 1}.weight", (c, 1 if i == 0 else c, 3, 3)), (f"conv{i + 1}.bias", (c,))]
    layout += [("proj.weight", (cc, c * rows * s.cols)), ("proj.bias", (cc,))]
    for b in range(len(s.dilations)):
        layout += [(f"taps{b}.weight", (cc, s.kernel, cc)), (f"taps{b}.bias", (cc,))]
    layout += [("head.weight", (s.outputs, cc)), ("head.bias", (s.outputs,))]
    out: list[tuple[str, tuple[int, ...]]] = []
    for name, dims in layout:
        out.append((name, dims))
        if is_quantized(name, s):
            out.append((name.replace(".weight", ".scale"), (dims[0],)))
    return out


def quantize_rows(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """int8 per output row (symmetric: the row's largest |w| -> 127) and the row scales."""
    rows = w.reshape(len(w), -1).astype(np.float64)
    peak = np.abs(rows).max(axis=1)
    scale = np.where(peak > 0, peak / 127, 1.0)
    q = np.clip(np.rint(rows / scale[:, None]), -127, 127).astype(np.int8)
    return q.reshape(w.shape), scale.astype(np.float32)


def pack_blob(shape: BlobShape, arrays: dict[str, np.ndarray]) -> bytes:
    """The blob's bytes from float arrays (an int8 blob quantizes its matrices here); the model id is
    the first 4 bytes of the payload's SHA-256 unless given."""
    shape.check()
    parts = []
    for name, dims in payload_layout(shape):
        if name.endswith(".scale"):
            continue  # written with its weights
        a = np.asarray(arrays[name], dtype="<f4")
        if a.shape != dims:
            raise BlobError(f"{name} has shape {a.shape}, the blob's layout needs {dims}")
        if not np.isfinite(a).all():
            raise BlobError(f"{name} holds NaN or infinite values: the model is broken, retrain it")
        if is_quantized(name, shape):
            q, scale = quantize_rows(a)
            parts += [q.tobytes(), scale.astype("<f4").tobytes()]
        else:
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
        WEIGHT_TYPES.index(shape.weight_type),
    )
    body = head + payload
    return body + struct.pack("<I", zlib.crc32(body))


def with_rate(blob: bytes, rate_hz: int) -> bytes:
    """The same blob labelled for another sample rate (header offset 16), its CRC-32 made again: for
    link tests and benchmarks, where what is sent matters, not what the weights mean."""
    b = bytearray(blob)
    b[16:20] = struct.pack("<I", rate_hz * 1000)
    b[-4:] = struct.pack("<I", zlib.crc32(bytes(b[:-4])))
    return bytes(b)


def parse_blob(data: bytes) -> tuple[BlobShape, dict[str, np.ndarray]]:
    """The shape and arrays of a blob, with the checks the band makes (same reasons)."""
    if len(data) < HEADER_BYTES + 4:
        raise BlobError(f"{len(data)} bytes is too short for a model blob (header alone is {HEADER_BYTES})")
    f = _HEAD.unpack_from(data)
    magic, version, header, total, model_id, rate_mhz, rows, cols, gap, c, cc, k, nd, dil, outputs, wtype = f
    if magic != MAGIC:
        raise BlobError(f"not a model blob: starts {magic!r}, not {MAGIC!r} (make one with telefmg export --on-device)")
    if version != VERSION or header != HEADER_BYTES:
        raise BlobError(f"blob format {version} (header {header} bytes); this version reads {VERSION}")
    if total > len(data):
        raise BlobError(f"blob truncated: header says {total} bytes, the file has {len(data)}")
    (stored,) = struct.unpack_from("<I", data, total - 4)
    if zlib.crc32(data[: total - 4]) != stored:
        raise BlobError("blob CRC-32 does not match: the file is damaged, export it again")
    if wtype >= len(WEIGHT_TYPES):
        raise BlobError(f"weight type {wtype}: this version reads {', '.join(WEIGHT_TYPES)} (0 to 1)")
    shape = BlobShape(
        rows, cols, gap, c, cc, k, tuple(dil[:nd]), outputs, rate_mhz / 1000, model_id, WEIGHT_TYPES[wtype]
    )
    shape.check()
    arrays, at = {}, HEADER_BYTES
    for name, dims in payload_layout(shape):
        size = int(np.prod(dims))
        dtype = "i1" if is_quantized(name, shape) else "<f4"
        if at + size * np.dtype(dtype).itemsize > total - 4:
            raise BlobError(f"blob size {total} does not match its shapes (it ends inside {name})")
        arrays[name] = np.frombuffer(data, dtype, size, at).reshape(dims)
        at += size * np.dtype(dtype).itemsize
    if at + 4 != total:
        raise BlobError(f"blob size {total} does not match its shapes ({at + 4} bytes)")
    return shape, arrays


def main(argv: list[str] | None = None) -> int:
    """`python -m telefmg.protocol.model_blob FILE.fmgm`: the checks the band makes, before a build
    puts the blob into an image (make teensy MODEL=)."""
    import sys

    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print("usage: python -m telefmg.protocol.model_blob FILE.fmgm", file=sys.stderr)
        return 2
    try:
        with open(args[0], "rb") as f:
            shape, _ = parse_blob(f.read())
    except (OSError, BlobError) as e:
        print(f"{args[0]}: {e}", file=sys.stderr)
        return 2
    print(
        f"{args[0]}: model {shape.model_id:08x}, {shape.rows}x{shape.cols} grid, {shape.rate_hz:g} Hz, "
        f"{shape.weight_type} weights"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
