"""Writes vectors/golden.json and vectors/negative.json from hand-written fields.

The hex is produced by the Python codec; the C++ tests check the same hex independently, so a
disagreement between the two codecs fails one side. Run: python protocol/make_vectors.py
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "host" / "src"))  # the driver, from source
from telefmg.protocol import MAX_PAYLOAD, MsgType, cobs_encode, crc16, encode, encode_frame, frame  # noqa: E402 (after the sys.path line)
from telefmg.protocol.vectors import outcomes  # noqa: E402 (after the sys.path line)

HERE = Path(__file__).parent / "vectors"


def band_map():
    return [
        {"bank": (ch // 7) // 2, "input": ((ch // 7) % 2) * 7 + ch % 7, "row": ch // 7, "col": ch % 7}
        for ch in range(28)
    ]


def glove_map():
    return [{"bank": 255, "input": ch, "row": ch // 5, "col": ch % 5} for ch in range(10)]


INFO_COMMON = dict(
    protocol_version=3,
    fw_major=1,
    fw_minor=0,
    fw_patch=0,
    rate_min=1,
    rate_max=1000,
    rate_default=40,
    rate_current=0,
    oversampling=4,
)
GOLDEN = [
    ("ping", MsgType.PING, {"token": 0xDEADBEEF}),
    ("get_info", MsgType.GET_INFO, {}),
    ("start_40hz", MsgType.START, {"rate_hz": 40, "oversampling": 4}),
    ("start_1khz_keep_oversampling", MsgType.START, {"rate_hz": 1000, "oversampling": 0}),
    ("stop", MsgType.STOP, {}),
    ("capture_baseline", MsgType.CAPTURE_BASELINE, {"frames": 200, "max_spread": 40}),
    ("get_baseline", MsgType.GET_BASELINE, {}),
    ("clear_baseline", MsgType.CLEAR_BASELINE, {}),
    ("set_settle_us", MsgType.SET_SETTLE_US, {"settle_us": 100}),
    ("get_stats", MsgType.GET_STATS, {}),
    ("reset_stats", MsgType.RESET_STATS, {}),
    ("model_begin", MsgType.MODEL_BEGIN, {"total_bytes": 600780}),
    ("model_chunk", MsgType.MODEL_CHUNK, {"offset": 240, "data": list(range(0, 240, 3))}),
    ("model_commit", MsgType.MODEL_COMMIT, {}),
    ("set_output_angles", MsgType.SET_OUTPUT, {"output": 2}),
    ("run_diag", MsgType.RUN_DIAG, {"reads": 32}),
    (
        "data_band",
        MsgType.DATA,
        {
            "seq": 7,
            "t_us": 175000,
            "flags": 0x04,
            "baseline_id": 3,
            "dropped": 0,
            "n": 28,
            "raw": [100 * i + (256 if i % 5 == 0 else 0) for i in range(28)],
        },
    ),
    (
        "data_band_overflow_saturated",
        MsgType.DATA,
        {
            "seq": 0xFFFFFFFF,
            "t_us": 0x80000000,
            "flags": 0x0B,
            "baseline_id": 0,
            "dropped": 12,
            "n": 28,
            "raw": [4095] + [0] * 27,
        },
    ),
    (
        "data_glove",
        MsgType.DATA,
        {
            "seq": 1,
            "t_us": 25000,
            "flags": 0,
            "baseline_id": 0,
            "dropped": 0,
            "n": 10,
            "raw": [1000 + 150 * i for i in range(10)],
        },
    ),
    (
        "info_band_usb",
        MsgType.INFO,
        dict(
            INFO_COMMON,
            device_kind=1,
            link=1,
            link_bytes_per_s=1_000_000,
            rate_link_max=1000,
            settle_us=100,
            grid_rows=4,
            grid_cols=7,
            n=28,
            sensors=band_map(),
            model_id=0,
            model_capacity=1 << 20,
            output=1,
        ),
    ),
    (
        "info_band_bluetooth",
        MsgType.INFO,
        dict(
            INFO_COMMON,
            device_kind=1,
            link=2,
            link_bytes_per_s=11520,
            rate_link_max=272,
            settle_us=100,
            grid_rows=4,
            grid_cols=7,
            n=28,
            sensors=band_map(),
            model_id=0x8A8A9DD2,
            model_capacity=393216,
            output=2,
        ),
    ),
    (
        "info_glove",
        MsgType.INFO,
        dict(
            INFO_COMMON,
            device_kind=2,
            link=1,
            link_bytes_per_s=1_000_000,
            rate_link_max=1000,
            settle_us=0,
            grid_rows=2,
            grid_cols=5,
            n=10,
            sensors=glove_map(),
            model_id=0,
            model_capacity=0,
            output=1,
        ),
    ),
    (
        "baseline_band",
        MsgType.BASELINE,
        {
            "id": 2,
            "frames": 200,
            "valid": 1,
            "n": 28,
            "mean": [800 + 10 * i for i in range(28)],
            "spread": [i % 9 for i in range(28)],
        },
    ),
    (
        "baseline_cleared",
        MsgType.BASELINE,
        {"id": 2, "frames": 0, "valid": 0, "n": 28, "mean": [0] * 28, "spread": [0] * 28},
    ),
    (
        "angles",
        MsgType.ANGLES,
        {
            "seq": 4321,
            "t_us": 108025000,
            "model_id": 0x8A8A9DD2,
            "n": 10,
            "centideg": [4512, 8033, -125, 0, 32767, -32768, 1, -1, 900, 12000],
        },
    ),
    (
        "diag_band",
        MsgType.DIAG,
        {
            "n_inputs": 14,
            "n": 28,
            "reads": 32,
            "rail": 4094,
            "bits_and": 0x0000,
            "bits_or": 0x0FFF,
            "elapsed_us": 71400,
            "off": [0] * 13 + [612],
            "level": [900 + 31 * i for i in range(28)],
            "lo": [898 + 31 * i for i in range(28)],
            "hi": [903 + 31 * i for i in range(28)],
            "settle_us": [12 + i for i in range(14)],
        },
    ),
    (
        "diag_glove",
        MsgType.DIAG,
        {
            "n_inputs": 10,
            "n": 10,
            "reads": 4,
            "rail": 4095,
            "bits_and": 0x0000,
            "bits_or": 0x0FFF,
            "elapsed_us": 25010,
            "off": [1200 + 100 * i for i in range(10)],
            "level": [1200 + 100 * i for i in range(10)],
            "lo": [1199 + 100 * i for i in range(10)],
            "hi": [1201 + 100 * i for i in range(10)],
            "settle_us": [0] * 10,
        },
    ),
    ("nak_diag_busy", MsgType.NAK, {"cmd_type": 0x0F, "code": 6, "detail": 0}),
    ("nak_model_rejected", MsgType.NAK, {"cmd_type": 0x0D, "code": 12, "detail": 4}),
    ("nak_model_mismatch_grid", MsgType.NAK, {"cmd_type": 0x0D, "code": 13, "detail": (1 << 24) | (8 << 8) | 8}),
    ("ack_ping", MsgType.ACK, {"cmd_type": 0x01, "value": 0xDEADBEEF}),
    ("ack_start", MsgType.ACK, {"cmd_type": 0x03, "value": 40}),
    ("nak_rate_exceeds_link", MsgType.NAK, {"cmd_type": 0x03, "code": 4, "detail": 138}),
    ("nak_baseline_moved", MsgType.NAK, {"cmd_type": 0x05, "code": 5, "detail": (11 << 16) | 312}),
    ("log", MsgType.LOG, {"level": 1, "text": "baseline restored from storage"}),
    (
        "stats",
        MsgType.STATS,
        {
            "frames_scanned": 1000,
            "frames_sent": 990,
            "frames_dropped": 10,
            "scan_overruns": 1,
            "rx_frames": 5,
            "rx_crc_errors": 2,
            "rx_framing_errors": 1,
            "rx_rejected": 1,
        },
    ),
]


def negative():
    ping = encode(MsgType.PING, {"token": 1})
    good = frame(ping)
    crc = crc16(ping) ^ 0x0100  # one bit off in the CRC's high byte
    bad_crc = cobs_encode(ping + bytes((crc & 0xFF, crc >> 8))) + b"\x00"
    truncated = frame(ping)[:-4] + b"\x00"  # last bytes lost on the line
    oversize = cobs_encode(bytes([0x11] * (MAX_PAYLOAD + 1))) + b"\x00"  # one byte over the limit
    cases = [
        ("bad_crc", bytes(bad_crc), ["bad_crc"]),
        ("truncated", truncated, None),
        ("junk_then_delimiter_then_frame", b"\x13\x37\xab" + b"\x00" + good, None),
        ("junk_glued_to_frame", b"\x13\x37" + good + good, None),
        ("oversize", oversize + good, ["too_long", "frame:ok:PING"]),
        ("unknown_type", frame(bytes([0x42, 1, 2])), ["frame:unknown_type"]),
        ("device_type_sent_to_device", frame(bytes([0x81])), ["frame:unknown_type"]),
        ("wrong_length_start", frame(bytes([0x03, 40])), ["frame:bad_length"]),
        ("empty_payload", frame(b""), ["too_short"]),
        ("cobs_code_past_end", b"\x05\x01\x02\x00", ["bad_cobs"]),
        ("idle_delimiters_then_frame", b"\x00\x00\x00" + good, ["frame:ok:PING"]),
    ]
    out = []
    for name, data, expect in cases:
        got = outcomes(data)
        if expect is not None and got != expect:
            raise SystemExit(f"{name}: codec says {got}, vector expects {expect}")
        out.append({"name": name, "hex": data.hex(), "expect": got})
    return out


def main() -> None:
    HERE.mkdir(exist_ok=True)
    golden = [{"name": n, "type": t.name, "fields": f, "hex": encode_frame(t, f).hex()} for n, t, f in GOLDEN]
    (HERE / "golden.json").write_text(json.dumps(golden, indent=1) + "\n")
    (HERE / "negative.json").write_text(json.dumps(negative(), indent=1) + "\n")
    print(f"wrote {len(golden)} golden and {len(negative())} negative vectors to {HERE}")


if __name__ == "__main__":
    main()
