"""Held-out evaluation: Table I (error per model), Table II (TCN per finger and joint), one-way ANOVA
and Tukey's HSD across models, as Markdown and JSON."""

from __future__ import annotations

import numpy as np

from telefmg.hand.joints import FINGERS

from .data import Session
from .metric import key

__all__ = ["prediction_errors", "table1", "table2", "stats_tests", "markdown_table1", "markdown_table2"]

WARMUP = 64  # frames skipped at each session start, the same for every model


def prediction_errors(preds: list[np.ndarray], sessions: list[Session]) -> np.ndarray:
    """Absolute errors (frames, outputs) of per-session predictions, each session past WARMUP: the
    frames every model, neural or classical, is scored on."""
    return np.concatenate([np.abs(p - s.y)[WARMUP:] for p, s in zip(preds, sessions, strict=True)])


def table1(errors: dict[str, np.ndarray], unit: str = "deg") -> dict:
    u = key(unit)
    return {
        name: {f"mean_{u}": float(e.mean()), f"std_{u}": float(e.mean(1).std()), "frames": int(len(e))}
        for name, e in errors.items()
    }


def table2(err: np.ndarray, joint_names=None) -> dict:
    """Per finger and joint for the glove's 10 angles; per named output for any other label set."""
    n = err.shape[1]
    if n == 10 and not joint_names:
        return {
            f: {
                "mcp": {"mean_deg": float(err[:, i].mean()), "std_deg": float(err[:, i].std())},
                "pip": {"mean_deg": float(err[:, 5 + i].mean()), "std_deg": float(err[:, 5 + i].std())},
            }
            for i, f in enumerate(FINGERS)
        }
    names = joint_names or [f"out{i}" for i in range(n)]
    return {names[i]: {"value": {"mean": float(err[:, i].mean()), "std": float(err[:, i].std())}} for i in range(n)}


def stats_tests(errors: dict[str, np.ndarray], max_samples: int = 5000, seed: int = 0, unit: str = "deg") -> dict:
    """One-way ANOVA and Tukey HSD on per-frame mean errors (subsampled: frames are autocorrelated)."""
    from scipy import stats

    rng = np.random.default_rng(seed)
    names = list(errors)
    groups = []
    for n in names:
        e = errors[n].mean(1)
        groups.append(e[rng.choice(len(e), size=min(max_samples, len(e)), replace=False)])
    anova = stats.f_oneway(*groups)
    tukey: list[dict] = []
    out = {"anova": {"F": float(anova.statistic), "p": float(anova.pvalue)}, "tukey": tukey}
    if len(groups) > 1:
        tk = stats.tukey_hsd(*groups)
        for i in range(len(names)):
            for j in range(i + 1, len(names)):
                tukey.append(
                    {
                        "a": names[i],
                        "b": names[j],
                        f"diff_{key(unit)}": float(groups[i].mean() - groups[j].mean()),
                        "p": float(tk.pvalue[i, j]),
                    }
                )
    return out


def markdown_table1(t1: dict, tests: dict | None = None, unit: str = "deg") -> str:
    u, shown = key(unit), unit or "each label's unit"
    lines = [f"| model | mean error ({shown}) | std ({shown}) |", "|---|---|---|"]
    for name, r in sorted(t1.items(), key=lambda kv: kv[1][f"mean_{u}"]):
        lines.append(f"| {name} | {r[f'mean_{u}']:.2f} | {r[f'std_{u}']:.2f} |")
    if tests:
        a = tests["anova"]
        lines.append("")
        lines.append(f"One-way ANOVA: F = {a['F']:.1f}, p = {a['p']:.2g}. Tukey HSD (p < 0.05 marked *):")
        lines.append("")
        lines.append(f"| a | b | a - b ({shown}) | p |")
        lines.append("|---|---|---|---|")
        for r in tests["tukey"]:
            lines.append(
                f"| {r['a']} | {r['b']} | {r[f'diff_{u}']:+.2f} | {r['p']:.2g}{' *' if r['p'] < 0.05 else ''} |"
            )
    return "\n".join(lines)


def markdown_table2(t2: dict, unit: str = "deg") -> str:
    first = next(iter(t2.values()))
    if "mcp" not in first:
        lines = [f"| output | mean error ({unit or 'its unit'}) | std |", "|---|---|---|"]
        for name, r in t2.items():
            lines.append(f"| {name} | {r['value']['mean']:.3f} | {r['value']['std']:.3f} |")
        return "\n".join(lines)
    lines = ["| finger | MCP mean (deg) | MCP std | PIP mean (deg) | PIP std |", "|---|---|---|---|---|"]
    for f, r in t2.items():
        lines.append(
            f"| {f} | {r['mcp']['mean_deg']:.2f} | {r['mcp']['std_deg']:.2f} | "
            f"{r['pip']['mean_deg']:.2f} | {r['pip']['std_deg']:.2f} |"
        )
    return "\n".join(lines)
