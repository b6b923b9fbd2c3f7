"""`python tools/slow_tests.py DURATIONS.txt`: writes tests/slow.txt, the node ids whose setup, call and
teardown took 8 s or more in a `pytest --durations=0` log (make test's own run: three workers on two
cores). `make test` leaves those out and `make test-slow` runs them; CI runs both."""

from __future__ import annotations

import re
import sys
from collections import Counter
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
THRESHOLD_S = 8.0
HEADER = """# Tests over 8 s on the 2-core development machine (pytest --durations=0 under make test's three
# workers): `make test` leaves them out, `make test-slow` runs them, CI runs both. One node id a line;
# the conftest also honours @pytest.mark.slow. Regenerate with tools/slow_tests.py DURATIONS.txt.
"""


def main(log: str) -> None:
    took: Counter[str] = Counter()
    for line in Path(log).read_text().splitlines():
        m = re.match(r"([\d.]+)s (?:call|setup|teardown)\s+(tests/\S+?::\S+)", line)
        if m:
            took[m.group(2)] += float(m.group(1))
    if not took:
        raise SystemExit(f"{log}: no durations in it; run pytest with --durations=0")
    slow = sorted(k for k, v in took.items() if v >= THRESHOLD_S)
    (REPO / "tests" / "slow.txt").write_text(HEADER + "\n".join(slow) + "\n")
    print(f"{len(slow)} of {len(took)} tests take {THRESHOLD_S:.0f} s or more: tests/slow.txt")


if __name__ == "__main__":
    main(sys.argv[1])
