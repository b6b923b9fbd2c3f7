"""`make version V=X.Y.Z`: VERSION is the one source of the release number; this writes it into the five
pyprojects (setuptools reads no file outside a project's folder), which tests/packaging/test_version.py
holds to it. The driver reports it from its installed metadata (`telefmg --version`)."""

import re
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGES = ("host", "hil_sim", "model_export", "teleop", "view")
VERSION_LINE = re.compile(r'^version = "[^"]*"$', re.M)


def main(argv: list[str]) -> int:
    if argv:
        if not re.fullmatch(r"\d+\.\d+\.\d+", argv[0]):
            print(f"set_version: {argv[0]!r} is not X.Y.Z", file=sys.stderr)
            return 2
        (REPO / "VERSION").write_text(argv[0] + "\n")
    version = (REPO / "VERSION").read_text().strip()
    for package in PACKAGES:
        path = REPO / package / "pyproject.toml"
        text, n = VERSION_LINE.subn(f'version = "{version}"', path.read_text(), count=1)
        if n != 1:
            print(f"set_version: no version line in {path}", file=sys.stderr)
            return 2
        path.write_text(text)
    print(f"version {version} in VERSION and {', '.join(PACKAGES)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
