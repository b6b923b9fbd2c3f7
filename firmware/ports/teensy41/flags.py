"""Prints the project's own warning flags for PlatformIO (`build_flags = !python ...` in
platformio.ini), from the one list every build reads: firmware/warning_flags.txt."""

import pathlib
import sys

flags = (pathlib.Path(__file__).parents[2] / "warning_flags.txt").read_text().split()
print(" ".join(flags + sys.argv[1:]))
