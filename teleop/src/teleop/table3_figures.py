"""Table III's figures: a column's success over every task, and the band's columns against the host's
(`telefmg table3 --on-device`)."""

from __future__ import annotations

import numpy as np

__all__ = ["success_pct", "on_device_gaps", "on_device_figures", "merge_on_device_figures"]


def success_pct(rates: dict) -> float:
    """A column's success over every task and attempt, percent."""
    return 100.0 * sum(r["success"] for r in rates.values()) / max(sum(r["attempts"] for r in rates.values()), 1)


def on_device_gaps(table: dict) -> dict:
    """Per host column with an "on band" twin: the band's success minus the host's, points, and the
    mean over them."""
    gaps = {
        col: round(success_pct(table[f"{col} on band"]) - success_pct(table[col]), 2)
        for col in table
        if f"{col} on band" in table
    }
    return {"columns": gaps, "mean": round(float(np.mean(list(gaps.values()))), 2) if gaps else 0.0}


def on_device_figures(result: dict) -> dict:
    """Table III on the band against the host, as bench/results.json figures: success over every
    host column and its band twin (percent) and the largest gap of one column (points)."""
    table, gaps = result["table"], result["on_device_gap_points"]["columns"]
    host = [success_pct(table[c]) for c in gaps]
    band = [success_pct(table[f"{c} on band"]) for c in gaps]
    return {
        "table3_host_success_pct": round(float(np.mean(host)), 2),
        "table3_ondevice_success_pct": round(float(np.mean(band)), 2),
        "table3_ondevice_gap_max_points": round(max(abs(g) for g in gaps.values()), 2),
    }


def merge_on_device_figures(path: str, result: dict) -> None:
    from telefmg.figures import merge_figures

    merge_figures(path, on_device_figures(result))
