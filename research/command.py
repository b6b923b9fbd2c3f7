"""The one way a study runs: `python -m research.NAME ARGS`, with the product's parser (defaults in the
help, one-line errors) and its error handling (a bad input is one line naming the fix, not a traceback)."""

from __future__ import annotations

import sys
from collections.abc import Callable

from telefmg.cli.args import Parser
from telefmg.errors import TeleFMGError

__all__ = ["run"]


def run(name: str, doc: str, add_args: Callable[[Parser], None], body: Callable, argv: list[str] | None = None) -> int:
    """Parse argv with the options add_args declares, then body(args); a TeleFMGError is one line, exit 2."""
    parser = Parser(prog=f"python -m research.{name}", description=doc)
    add_args(parser)
    args = parser.parse_args(argv)
    try:
        return int(body(args) or 0)
    except TeleFMGError as e:
        print(f"{parser.prog}: error {e}", file=sys.stderr)
        return 2
