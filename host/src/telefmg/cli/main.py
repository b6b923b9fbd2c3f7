"""`telefmg` command line. Every error exits non-zero with one line: `telefmg: error E<code> <name>: ...`."""

from __future__ import annotations

import argparse
import importlib
import sys
from importlib import metadata

from telefmg import __version__
from telefmg.errors import TeleFMGError

from .args import Parser

__all__ = ["main", "build_parser"]

DRIVER_COMMANDS = (
    "telefmg.cli.device",
    "telefmg.cli.record",
    "telefmg.cli.infer",
    "telefmg.cli.on_device",
    "telefmg.cli.selftest",
    "telefmg.cli.importing",
)
PLUGIN_GROUP = "telefmg.cli"  # other packages add subcommands through this entry point group
OPTIONAL = {
    "telefmg-sim": "sim, sim-dataset, sim-plot (the emulator)",
    "telefmg-models": "train, evaluate, benchmark, finetune, importance, export, external-check",
    "telefmg-teleop": "teleop, demo, table3",
}


def _installed(dist: str) -> bool:
    try:
        metadata.distribution(dist)
    except metadata.PackageNotFoundError:
        return False
    return True


def build_parser() -> argparse.ArgumentParser:
    missing = [f"  pip install {d}: {what}" for d, what in OPTIONAL.items() if not _installed(d)]
    parser = Parser(
        prog="telefmg",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="TeleFMG: force-myography band, glove, models and robot-hand teleoperation. Ports are a "
        "device path, any pyserial URL, or sim:// for the emulator.",
        epilog=("more commands come with:\n" + "\n".join(missing)) if missing else None,
    )
    parser.add_argument("--version", action="version", version=f"telefmg {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for module in DRIVER_COMMANDS:
        importlib.import_module(module).register(sub)
    for ep in sorted(metadata.entry_points(group=PLUGIN_GROUP), key=lambda e: e.name):
        try:
            register = ep.load()
        except ImportError as e:  # an optional package whose own dependencies are missing
            print(f"telefmg: the {ep.name} commands are unavailable: {e}", file=sys.stderr)
            continue
        register(sub)
    for action in sub._choices_actions:  # a command's one-line help is its description too
        p = sub.choices[action.dest]
        p.description = p.description or action.help
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except TeleFMGError as e:
        if args.debug:
            raise
        print(f"telefmg: error {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0
    except Exception as e:  # a bug, not bad input: say so in one line
        if args.debug:
            raise
        print(f"telefmg: internal error {type(e).__name__}: {e} (rerun with --debug for a traceback)", file=sys.stderr)
        return 3
