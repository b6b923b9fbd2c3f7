"""The last self-test of each port, so `record`, `calibrate` and `info` can say when a band last failed.
Kept in $XDG_STATE_HOME/telefmg/selftest.json (~/.local/state by default); one small JSON object."""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path
from typing import Any, TextIO

from .findings import Report

__all__ = ["remember", "last_result", "warn_if_failed", "store_path"]


def store_path() -> Path:
    base = os.environ.get("XDG_STATE_HOME") or str(Path.home() / ".local" / "state")
    return Path(base) / "telefmg" / "selftest.json"


def _load() -> dict[str, Any]:
    try:
        data = json.loads(store_path().read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def remember(port: str, report: Report) -> None:
    data = _load()
    data[port] = {
        "passed": report.passed,
        "when": time.strftime("%Y-%m-%d %H:%M:%S"),
        "distrusted_cells": report.distrusted(),
        "findings": [f"{f.kind} {f.where}" for f in report.findings if f.fails],
    }
    path = store_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps(data, indent=1) + "\n")
        tmp.replace(path)
    except OSError as e:  # a read-only home must not lose the result the person just saw
        print(f"telefmg: note: the self-test result was not kept ({e})", file=sys.stderr)


def last_result(port: str) -> dict[str, Any] | None:
    entry = _load().get(port)
    return entry if isinstance(entry, dict) else None


def warn_if_failed(port: str, out: TextIO = sys.stderr) -> list[int]:
    """Says so when this port's band last failed its self-test; returns the cells to distrust."""
    last = last_result(port)
    if not last or last.get("passed", True):
        return []
    cells = [int(c) for c in last.get("distrusted_cells", [])]
    print(
        f"telefmg: warning: this band failed its self-test on {last.get('when', '?')} "
        f"(cells {cells or 'none'}: {'; '.join(last.get('findings', [])[:3])}); "
        f"fix it (docs/HARDWARE.md) and run telefmg selftest --port {port} again",
        file=out,
    )
    return cells
