"""The `telefmg` command line, on top of everything: main (the parser, plug-ins from other packages
through the `telefmg.cli` entry points, one-line errors), args (the argument vocabulary every package's
commands share), and one module per command family (device, record, infer, on_device). Only command
modules import these."""

from .main import build_parser, main

__all__ = ["build_parser", "main"]
