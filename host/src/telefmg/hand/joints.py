"""Joint and finger naming shared by the glove, recordings, models and retargeting."""

from __future__ import annotations

__all__ = ["FINGERS", "JOINT_NAMES", "JOINT_UNITS", "JOINT_LIMITS_DEG"]

FINGERS = ("thumb", "index", "middle", "ring", "little")
# Glove channel order (firmware/core/board.cpp): MCP of the five fingers, then PIP (IP for the thumb).
JOINT_NAMES = tuple(f"{f}_mcp" for f in FINGERS) + tuple(f"{f}_pip" for f in FINGERS)
JOINT_UNITS = "deg"
JOINT_LIMITS_DEG = {
    **{f"{f}_mcp": (0.0, 90.0) for f in FINGERS},
    **{f"{f}_pip": (0.0, 100.0) for f in FINGERS},
    "thumb_mcp": (0.0, 60.0),
    "thumb_pip": (0.0, 80.0),
}
