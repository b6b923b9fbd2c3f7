"""`telefmg` command line. Every error exits non-zero with one line: `telefmg: error E<code> <name>: ...`."""
from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .errors import ErrorCode, TeleFMGError

__all__ = ["main", "build_parser"]

# Subcommand groups: module path -> what to install when it is missing.
PLUGINS = [
    ("telefmg.cli_device", None),
    ("telefmg.cli_record", None),
    ("hil_sim.cli", "the emulator: pip install -e hil_sim"),
    ("model_export.cli", "the model tools: pip install -e model_export (torch)"),
    ("telefmg.cli_infer", None),
]  # hint None: part of the driver itself, so an ImportError there is a bug and is raised
MISSING = {"hil_sim.cli": ["sim", "sim-dataset"],
           "model_export.cli": ["train", "evaluate", "benchmark", "finetune", "importance", "export", "import-external", "table3"]}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="telefmg", description="TeleFMG: force-myography band, glove, models "
                                     "and robot-hand teleoperation. Ports are any pyserial URL, a device path, "
                                     "or sim:// for the built-in emulator.")
    parser.add_argument("--version", action="version", version=f"telefmg {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module, hint in PLUGINS:
        try:
            importlib.import_module(module).register(sub)
        except ImportError as e:
            if hint is None:
                raise
            for name in MISSING.get(module, []):
                p = sub.add_parser(name, help=f"(unavailable: needs {hint})", add_help=False)
                p.set_defaults(func=_missing(hint or str(e)))
    return parser


def _missing(hint: str):
    def run(_args):
        raise TeleFMGError(ErrorCode.MISSING_EXTRA, f"this command needs {hint}")
    return run


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra and getattr(args, "func", None) is not None and not getattr(args, "_accept_extra", False):
        parser.error(f"unrecognized arguments: {' '.join(extra)}")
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


if __name__ == "__main__":
    sys.exit(main())
