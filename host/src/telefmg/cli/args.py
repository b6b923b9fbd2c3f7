"""Checked numbers for every CLI option, each with its allowed range in the message, and the parser
that turns a bad argument into one line: `telefmg: error E70 bad_argument: ...`."""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable
from typing import Any, NoReturn

from telefmg.errors import ErrorCode

__all__ = [
    "Parser",
    "OldSpelling",
    "number",
    "whole",
    "RATE_HZ",
    "FRAMES",
    "BASELINE_FRAMES",
    "SPREAD",
    "SECONDS",
    "COUNT",
    "SEED",
]


def number(
    lo: float | None = None, hi: float | None = None, *, above: float | None = None, what: str = "a number"
) -> Callable[[str], float]:
    """A finite float in [lo, hi] (or > above)."""
    rng = " and ".join(
        x
        for x in (
            f"> {above:g}" if above is not None else "",
            f">= {lo:g}" if lo is not None else "",
            f"<= {hi:g}" if hi is not None else "",
        )
        if x
    )

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        ok = (
            math.isfinite(value)
            and (lo is None or value >= lo)
            and (hi is None or value <= hi)
            and (above is None or value > above)
        )
        if not ok:
            raise argparse.ArgumentTypeError(f"{text!r} is not allowed: {what} {rng}".rstrip())
        return value

    return parse


def whole(lo: int | None = None, hi: int | None = None, what: str = "a whole number") -> Callable[[str], int]:
    """An integer in [lo, hi]."""
    rng = " ".join(x for x in (f"from {lo}" if lo is not None else "", f"to {hi}" if hi is not None else "") if x)

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = None
        if value is None or (lo is not None and value < lo) or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"{text!r} is not allowed: {what} {rng}".rstrip())
        return value

    return parse


RATE_HZ = whole(1, 65535, "a rate in Hz, a whole number")  # the wire's u16; the device says its own limit
FRAMES = whole(1, 4096, "a frame count")  # the device's baseline capture limit
BASELINE_FRAMES = whole(0, 4096, "a frame count")  # the same, where 0 means no capture
SPREAD = whole(1, 4095, "a spread in ADC counts")  # 12-bit counts
SECONDS = number(above=0, hi=1e7, what="seconds, a number")
COUNT = whole(1, None, "a frame count, a whole number")
SEED = whole(0, 2**31 - 1, "a seed, a whole number")


class OldSpelling(argparse.Action):
    """An option that also answers to an old spelling for one release: `old` works, with a one-line note.
    add_argument("--port", "--band", action=OldSpelling, old=("--band",), ...)"""

    def __init__(self, option_strings: list[str], dest: str, old: tuple[str, ...] = (), **kwargs: Any) -> None:
        self.old = tuple(old)
        super().__init__(option_strings, dest, **kwargs)

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: Any,
        option_string: str | None = None,
    ) -> None:
        if option_string in self.old:
            print(
                f"telefmg: note: {option_string} is now {self.option_strings[0]}; "
                "the old spelling goes in the next release",
                file=sys.stderr,
            )
        setattr(namespace, self.dest, values)


class DefaultsHelp(argparse.ArgumentDefaultsHelpFormatter):
    """Each option's default written once, by argparse: appended unless the help already says what the
    default is (an option whose default is worked out at run time says so in its own words) or there is
    nothing to say (None, a flag's False)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        return super()._get_help_string(action) or text


class Parser(argparse.ArgumentParser):
    """Every option's default in its help, the help as the description, and one-line errors."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", DefaultsHelp)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        print(
            f"telefmg: error E{int(ErrorCode.BAD_ARGUMENT)} bad_argument: {self.prog}: {message}; "
            f"see {self.prog} --help",
            file=sys.stderr,
        )
        sys.exit(2)
