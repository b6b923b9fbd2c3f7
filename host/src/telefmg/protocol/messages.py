"""Message layouts of protocol/PROTOCOL.md, declared once, with encode/decode to field dicts."""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from typing import Any

from .framing import frame, unframe
from .wire import MAX_ANGLES, MAX_CHANNELS, MAX_LOG_TEXT, MAX_MODEL_CHUNK, MsgType

__all__ = ["LAYOUTS", "Message", "encode", "decode", "encode_frame", "decode_frame", "ProtocolError", "field_offsets"]


class ProtocolError(ValueError):
    """A payload whose type is unknown or whose length does not match its layout."""


# Each field: (name, struct code) for scalars, (name, "H[n]") for an n-long array counted by field n,
# (name, "sensors[n]") for the sensor map, (name, "text") for the rest of the body as UTF-8.
LAYOUTS: dict[MsgType, list[tuple[str, str]]] = {
    MsgType.PING: [("token", "I")],
    MsgType.GET_INFO: [],
    MsgType.START: [("rate_hz", "H"), ("oversampling", "B")],
    MsgType.STOP: [],
    MsgType.CAPTURE_BASELINE: [("frames", "H"), ("max_spread", "H")],
    MsgType.GET_BASELINE: [],
    MsgType.CLEAR_BASELINE: [],
    MsgType.SET_SETTLE_US: [("settle_us", "H")],
    MsgType.GET_STATS: [],
    MsgType.RESET_STATS: [],
    MsgType.MODEL_BEGIN: [("total_bytes", "I")],
    MsgType.MODEL_CHUNK: [("offset", "I"), ("data", "bytes")],
    MsgType.MODEL_COMMIT: [],
    MsgType.SET_OUTPUT: [("output", "B")],
    MsgType.RUN_DIAG: [("reads", "B")],
    MsgType.DATA: [
        ("seq", "I"),
        ("t_us", "I"),
        ("flags", "B"),
        ("baseline_id", "H"),
        ("dropped", "H"),
        ("n", "B"),
        ("raw", "H[n]"),
    ],
    MsgType.INFO: [
        ("protocol_version", "B"),
        ("fw_major", "B"),
        ("fw_minor", "B"),
        ("fw_patch", "B"),
        ("device_kind", "B"),
        ("link", "B"),
        ("link_bytes_per_s", "I"),
        ("rate_min", "H"),
        ("rate_max", "H"),
        ("rate_default", "H"),
        ("rate_link_max", "H"),
        ("rate_current", "H"),
        ("settle_us", "H"),
        ("oversampling", "B"),
        ("grid_rows", "B"),
        ("grid_cols", "B"),
        ("n", "B"),
        ("sensors", "sensors[n]"),
        ("model_id", "I"),
        ("model_capacity", "I"),
        ("output", "B"),
    ],
    MsgType.BASELINE: [("id", "H"), ("frames", "H"), ("valid", "B"), ("n", "B"), ("mean", "H[n]"), ("spread", "H[n]")],
    MsgType.ACK: [("cmd_type", "B"), ("value", "I")],
    MsgType.NAK: [("cmd_type", "B"), ("code", "B"), ("detail", "I")],
    MsgType.LOG: [("level", "B"), ("text", "text")],
    MsgType.ANGLES: [("seq", "I"), ("t_us", "I"), ("model_id", "I"), ("n", "B"), ("centideg", "h[n]")],
    MsgType.DIAG: [
        ("n_inputs", "B"),
        ("n", "B"),
        ("reads", "B"),
        ("rail", "H"),
        ("bits_and", "H"),
        ("bits_or", "H"),
        ("elapsed_us", "I"),
        ("off", "H[n_inputs]"),
        ("level", "H[n]"),
        ("lo", "H[n]"),
        ("hi", "H[n]"),
        ("settle_us", "H[n_inputs]"),
    ],
    MsgType.STATS: [
        (name, "I")
        for name in (
            "frames_scanned",
            "frames_sent",
            "frames_dropped",
            "scan_overruns",
            "rx_frames",
            "rx_crc_errors",
            "rx_framing_errors",
            "rx_rejected",
        )
    ],
}
SENSOR_KEYS = ("bank", "input", "row", "col")


def _array(code: str) -> tuple[str, str] | None:
    """'H[n]' -> ('H', 'n'): a u16 (or i16, 'h') array counted by an earlier field."""
    if len(code) > 3 and code[0] in "Hh" and code[1] == "[" and code.endswith("]") and code != "sensors[n]":
        return code[0], code[2:-1]
    return None


def field_offsets(msg_type: MsgType) -> dict[str, tuple[int, str]]:
    """Offset in the payload (type byte = 0) and struct code of each field, up to and including the
    first variable-length one (whose offset is where its data starts)."""
    out, pos = {}, 1
    for name, code in LAYOUTS[msg_type]:
        out[name] = (pos, code)
        if _array(code) or code in ("sensors[n]", "text", "bytes"):
            break
        pos += struct.calcsize("<" + code)
    return out


@dataclass
class Message:
    type: MsgType
    fields: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> Any:
        return self.fields[key]


def encode(msg_type: MsgType | int, fields: dict[str, Any] | None = None) -> bytes:
    """Fields -> `type | body` (no CRC, no COBS)."""
    msg_type = MsgType(msg_type)
    fields = fields or {}
    out = bytearray([msg_type])
    for name, code in LAYOUTS[msg_type]:
        value = fields[name]
        array = _array(code)
        if array:
            if len(value) != fields[array[1]]:
                raise ProtocolError(f"{name} has {len(value)} values but {array[1]} = {fields[array[1]]}")
            out += struct.pack(f"<{len(value)}{code[0]}", *value)
        elif code == "bytes":
            if not 0 < len(value) <= MAX_MODEL_CHUNK:
                raise ProtocolError(f"{name} has {len(value)} bytes (1 to {MAX_MODEL_CHUNK})")
            out += bytes(value)
        elif code == "sensors[n]":
            for s in value:
                out += bytes(s[k] for k in SENSOR_KEYS)
        elif code == "text":
            out += value.encode("utf-8")[:MAX_LOG_TEXT]
        else:
            out += struct.pack("<" + code, value)
    return bytes(out)


def decode(payload: bytes) -> Message:
    """`type | body` -> Message. Raises ProtocolError on an unknown type or a wrong length."""
    if not payload:
        raise ProtocolError("empty payload")
    try:
        msg_type = MsgType(payload[0])
    except ValueError:
        raise ProtocolError(f"unknown message type 0x{payload[0]:02x}") from None
    body, pos = payload[1:], 0
    fields: dict[str, Any] = {}
    try:
        for name, code in LAYOUTS[msg_type]:
            array = _array(code)
            if array:
                n = fields[array[1]]
                limit = MAX_CHANNELS if code[0] == "H" else MAX_ANGLES
                if n > limit:
                    raise ProtocolError(f"{array[1]} = {n} exceeds {limit}")
                fields[name] = list(struct.unpack_from(f"<{n}{code[0]}", body, pos))
                pos += 2 * n
            elif code == "bytes":
                fields[name] = list(body[pos:])  # a list like every other array field
                if not 0 < len(fields[name]) <= MAX_MODEL_CHUNK:
                    raise ProtocolError(f"{msg_type.name} carries {len(fields[name])} bytes (1 to {MAX_MODEL_CHUNK})")
                pos = len(body)
            elif code == "sensors[n]":
                n = fields["n"]
                if n > MAX_CHANNELS:
                    raise ProtocolError(f"n = {n} exceeds {MAX_CHANNELS} channels")
                fields[name] = [dict(zip(SENSOR_KEYS, body[pos + 4 * i : pos + 4 * i + 4])) for i in range(n)]
                if pos + 4 * n > len(body):
                    raise struct.error("short")
                pos += 4 * n
            elif code == "text":
                fields[name] = body[pos:].decode("utf-8", errors="replace")
                pos = len(body)
            else:
                (fields[name],) = struct.unpack_from("<" + code, body, pos)
                pos += struct.calcsize(code)
    except struct.error:
        raise ProtocolError(f"{msg_type.name} body too short ({len(body)} bytes)") from None
    if pos != len(body):
        raise ProtocolError(f"{msg_type.name} body has {len(body) - pos} extra bytes")
    return Message(msg_type, fields)


def encode_frame(msg_type: MsgType | int, fields: dict[str, Any] | None = None) -> bytes:
    return frame(encode(msg_type, fields))


def decode_frame(encoded: bytes) -> Message:
    """One COBS block with or without its trailing 0x00. Raises FramingError or ProtocolError."""
    if encoded.endswith(b"\x00"):
        encoded = encoded[:-1]
    return decode(unframe(encoded))
