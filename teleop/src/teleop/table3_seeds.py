"""Table III over several evaluation seeds (`telefmg table3 --seeds 7,17,27,37,47 --jobs 2`): one seed
moves a column by 15 points, so each figure is a mean over seeds with its spread. Each seed is a whole
`run_table3` (new attempts, new fine-tuning recordings) in a worker process of its own.

Figures (bench/results.json with --results):
- table3_train_success_pct, table3_train_min_task_pct: the train user on a new donning, all tasks and
  its weakest task (mean over seeds per task, then the lowest);
- table3_new_users_before_pct, table3_new_users_after_pct (the guarded fine-tuning: the product's),
  table3_new_users_paper_after_pct (the paper's recipe), table3_worse_after_count: new users whose
  guarded result is below their before, over the seeds' mean;
- table3_exact_success_pct: the users' own angles (the harness's ceiling);
- the `_snapped` twins where the pose snapper ran."""

from __future__ import annotations

import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context

import numpy as np

from .table3_figures import success_pct

__all__ = ["SeedRun", "run_table3_seeds", "seed_summary", "seed_figures", "markdown_seeds"]


@dataclass(frozen=True)
class SeedRun:
    """What every seed's run_table3 shares (picklable: it crosses into the workers)."""

    checkpoint: str | None
    users: tuple[str, ...]
    attempts: int
    finetune_minutes: float
    epochs: int
    lr: float
    snap: dict | None = None
    guarded: bool = True
    extra: dict = field(default_factory=dict)


def _one_seed(run: SeedRun, seed: int) -> dict:
    import torch

    torch.set_num_threads(1)  # one core a worker: the workers share the machine
    from model_export.registry import shipped_checkpoint
    from model_export.trained import TrainedModel

    from .pose_snap import SnapConfig
    from .table3 import run_table3

    model = TrainedModel.load(run.checkpoint or shipped_checkpoint())
    snap = SnapConfig(**run.snap) if run.snap is not None else None
    quiet = lambda line: print(f"[seed {seed}] {line}", flush=True)  # noqa: E731
    return run_table3(
        model,
        run.users,
        run.attempts,
        run.finetune_minutes,
        run.epochs,
        run.lr,
        seed,
        log=quiet,
        guarded=run.guarded,
        snap=snap,
    )


def run_table3_seeds(run: SeedRun, seeds: Sequence[int], jobs: int = 2) -> dict:
    """{seed: run_table3 result} for every seed, `jobs` at a time, and their summary."""
    jobs = max(1, min(jobs, len(seeds), os.cpu_count() or 1))
    if jobs == 1:
        per_seed = {s: _one_seed(run, s) for s in seeds}
    else:
        with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as pool:
            futures = {s: pool.submit(_one_seed, run, s) for s in seeds}
            per_seed = {s: f.result() for s, f in futures.items()}
    return {"seeds": {str(s): r for s, r in per_seed.items()}, "summary": seed_summary(per_seed)}


def _kind(column: str) -> tuple[str, str]:
    """'user2 guarded snapped' -> ('user2', 'guarded snapped'); 'exact angles' -> ('exact', 'angles')."""
    user, _, kind = column.partition(" ")
    return user, kind


def seed_summary(per_seed: dict) -> dict:
    """Per column: all-task success mean and s.d. over seeds, and per task the mean; per new user and
    kind the seeds' mean, for the worse-after count."""
    columns: dict[str, list[float]] = {}
    tasks: dict[str, dict[str, list[float]]] = {}
    for result in per_seed.values():
        for col, rates in result["table"].items():
            columns.setdefault(col, []).append(success_pct(rates))
            for task, r in rates.items():
                tasks.setdefault(col, {}).setdefault(task, []).append(100.0 * r["success"] / max(r["attempts"], 1))
    return {
        "columns": {
            c: {"mean": round(float(np.mean(v)), 2), "sd": round(float(np.std(v)), 2), "seeds": len(v)}
            for c, v in columns.items()
        },
        "tasks": {c: {t: round(float(np.mean(v)), 1) for t, v in ts.items()} for c, ts in tasks.items()},
    }


def _new_users(summary: dict, kind: str) -> dict[str, float]:
    out = {}
    for col, stats in summary["columns"].items():
        user, k = _kind(col)
        if user not in ("train", "exact") and k == kind:
            out[user] = stats["mean"]
    return out


def seed_figures(summary: dict) -> dict:
    cols, tasks = summary["columns"], summary["tasks"]
    figures: dict[str, float] = {}
    for suffix in ("", " snapped"):
        tag = suffix.strip().replace(" ", "_")

        def name(base: str, tag: str = tag) -> str:
            return f"{base}_{tag}_pct" if tag else f"{base}_pct"

        train = f"train before{suffix}"
        if train not in cols:
            continue
        figures[name("table3_train_success")] = cols[train]["mean"]
        figures["table3_train_success_sd_points" + (f"_{tag}" if tag else "")] = cols[train]["sd"]
        figures[name("table3_train_min_task")] = min(tasks[train].values())
        before = _new_users(summary, f"before{suffix}")
        after = _new_users(summary, f"guarded{suffix}")
        paper = _new_users(summary, f"after{suffix}")
        if before:
            figures[name("table3_new_users_before")] = round(float(np.mean(list(before.values()))), 2)
        if after:
            figures[name("table3_new_users_after")] = round(float(np.mean(list(after.values()))), 2)
            worse = sum(after[u] < before[u] for u in after if u in before)
            figures["table3_worse_after_count" + (f"_{tag}" if tag else "")] = float(worse)
        if paper:
            figures[name("table3_new_users_paper_after")] = round(float(np.mean(list(paper.values()))), 2)
    if "exact angles" in cols:
        figures["table3_exact_success_pct"] = cols["exact angles"]["mean"]
    return figures


def markdown_seeds(result: dict) -> str:
    """The seeds' table: per column the mean over seeds (s.d.), then per task the train user's means."""
    summary = result["summary"]
    seeds = ", ".join(result["seeds"])
    lines = [
        f"Mean over seeds {seeds} (s.d. across seeds), success over all tasks:",
        "",
        "| column | all tasks | "
        + " | ".join(t.replace("_", " ") for t in next(iter(summary["tasks"].values())))
        + " |",
        "|---" * (2 + len(next(iter(summary["tasks"].values())))) + "|",
    ]
    for col, stats in summary["columns"].items():
        per_task = " | ".join(f"{v:.0f}" for v in summary["tasks"][col].values())
        lines.append(f"| {col} | {stats['mean']:.1f} % ({stats['sd']:.1f}) | {per_task} |")
    figs = seed_figures(summary)
    lines += ["", "Figures: " + ", ".join(f"`{k}` {v:g}" for k, v in figs.items()) + "."]
    return "\n".join(lines) + "\n"
