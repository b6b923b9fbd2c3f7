"""A device's NAK in words: why it refused a command (the model upload's refusals included), and the
TeleFMGError that carries the reason and the raw NAK to the caller."""

from __future__ import annotations

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import Message, MsgType, NakCode
from telefmg.protocol.model_blob import BLOB_ERRORS

__all__ = ["nak_reason", "nak_error", "model_nak_reason"]


def nak_reason(m: Message) -> str:
    code, detail, cmd = m["code"], m["detail"], m["cmd_type"]
    model = model_nak_reason(code, detail)
    if model is not None:
        return model
    if code == NakCode.RATE_EXCEEDS_LINK:
        return f"rate exceeds the link's budget; the highest rate that fits is {detail} Hz"
    if code == NakCode.BASELINE_MOVED:
        return (
            f"the arm moved during capture: channel {detail >> 16} spread {detail & 0xFFFF} counts; "
            "relax the arm and try again, or raise max_spread"
        )
    if code == NakCode.BUSY and cmd == MsgType.SET_OUTPUT:
        return "the output is fixed while streaming (the link budget was set at START): stop, then set it"
    if code == NakCode.OUT_OF_RANGE:
        if cmd == MsgType.CAPTURE_BASELINE:
            return f"frames must be 1..{detail} and max_spread at least 1"
        if cmd == MsgType.START:
            return f"the rate must be 1..{detail} Hz" if detail else "that oversampling is not supported"
        if cmd == MsgType.SET_SETTLE_US:
            return f"the settle time must be at most {detail} us"
        if cmd in (MsgType.MODEL_CHUNK, MsgType.MODEL_COMMIT):
            return f"the upload is out of step: the band holds {detail} bytes; upload the model again"
        if cmd == MsgType.SET_OUTPUT:
            return "the output must be DATA, ANGLES or both (bits 1, 2 or 3)"
        return f"value out of range (limit {detail})"
    try:
        return NakCode(code).name.lower()
    except ValueError:
        return f"code {code}"


def nak_error(cmd: MsgType, m: Message) -> TeleFMGError:
    code = {NakCode.RATE_EXCEEDS_LINK: ErrorCode.RATE_REFUSED, NakCode.BASELINE_MOVED: ErrorCode.BASELINE_REFUSED}.get(
        m["code"], ErrorCode.NAK
    )
    err = TeleFMGError(code, f"device refused {cmd.name}: {nak_reason(m)}")
    err.nak = m  # type: ignore[attr-defined]  # for callers that want the raw detail
    return err


def model_nak_reason(code: int, detail: int) -> str | None:
    """Why the band refused a model, in words (None: not a model refusal)."""
    if code == NakCode.MODEL_TOO_LARGE:
        return f"the model is larger than the {detail} bytes this band can take over the wire" + (
            "" if detail else " (this device takes no uploads)"
        )
    if code == NakCode.MODEL_REJECTED:
        why = BLOB_ERRORS[detail] if detail < len(BLOB_ERRORS) else f"check {detail}"
        return f"the band's check of the blob failed: {why}; export it again with telefmg export --on-device"
    if code == NakCode.MODEL_MISMATCH:
        reason, value = detail >> 24, detail & 0xFFFFFF
        if reason == 1:
            return f"the model is for a {value >> 8}x{value & 0xFF} grid, not this band's"
        if reason == 2:
            return f"the model runs at {value} Hz: stream at that rate (or retrain at this one)"
        return f"the model needs {value} floats of working memory, more than this band sets aside"
    if code == NakCode.NO_MODEL:
        return "the band has no model: upload one with telefmg upload-model"
    return None
