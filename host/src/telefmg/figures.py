"""Measured figures in a flat JSON object, name to number (bench/results.json): merged, never replaced,
so each target that measures some of them keeps the others'."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["merge_figures"]


def merge_figures(path: str | Path, figures: dict[str, float]) -> None:
    """Adds figures (name -> number) to the flat JSON at path, keeping the others."""
    p = Path(path)
    merged = json.loads(p.read_text()) if p.exists() else {}
    merged.update(figures)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(merged, indent=1) + "\n")
