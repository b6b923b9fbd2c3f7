"""New users: fine-tune a trained model on a small share of a new user's data (lr 1e-5, 8 epochs, as
in the paper) and measure the error against the share. The paper's lr only works with the paper's
count of steps (an epoch = every window of the new data once) and batch norm kept at the base
statistics (research/finetune_study.py measured both)."""

from __future__ import annotations

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .config import TrainConfig
from .data import Session
from .train import train_model
from .trained import TrainedModel

__all__ = ["take_fraction", "finetune", "finetune_curve", "plot_curve", "RECIPE"]

# the paper's recipe (lr 1e-5, 8 epochs), made to work: its own count of steps, batch norm frozen
RECIPE: dict = {"lr": 1e-5, "epochs": 8, "paper_epochs": True, "freeze_batchnorm": True}


def take_fraction(sessions: list[Session], n_frames: int, pieces: int = 1) -> list[Session]:
    """n_frames of the new user's sessions. pieces=1: the first ones, in order. pieces > 1: that many
    equal runs spread evenly over the sessions (each session's share of runs and frames in proportion
    to its length), so the share holds every phase of a long protocol recording, as a shorter
    recording of the same protocol would (the protocol ends with its hardest poses)."""
    if pieces <= 1:
        out, left = [], n_frames
        for s in sessions:
            if left <= 0:
                break
            k = min(left, len(s))
            out.append(Session(s.name, s.user, s.x[:k], s.y[:k], s.rate_hz))
            left -= k
        return out
    total = sum(len(s) for s in sessions)
    size = max(1, min(n_frames, total) // pieces)
    out = []
    for s in sessions:
        runs = min(max(1, round(pieces * len(s) / total)), len(s) // size)
        starts = np.linspace(0, len(s) - size, runs).astype(int) if runs > 1 else [0]
        for k, a in enumerate(starts[:runs]):
            out.append(Session(f"{s.name}/part{k}", s.user, s.x[a : a + size], s.y[a : a + size], s.rate_hz))
    return out


PAPER_BATCH = 32  # windows per step; the paper does not give its batch, Keras's default is assumed


def finetune(
    trained: TrainedModel,
    sessions: list[Session],
    epochs: int = 8,
    lr: float = 1e-5,
    seed: int = 0,
    progress: bool = False,
    paper_epochs: bool = False,
    freeze_batchnorm: bool = False,
    validation: list[Session] | None = None,
    patience: int | None = None,
) -> TrainedModel:
    """A copy of `trained` trained further on `sessions`. paper_epochs: an epoch is every window of the
    new data once, PAPER_BATCH windows a step (as the paper's recipe counts them); otherwise the
    trainer's own epoch (every frame once as a target, about 3,600 targets a step for the TCN, so
    8 epochs over 1 % of the data are a handful of steps). freeze_batchnorm: the batch-norm layers
    keep the base model's running statistics instead of drifting to each small batch. validation:
    sessions kept out of the training whose error stops it (the best epoch is kept) after `patience`
    epochs without a gain (default: never stop early)."""
    cfg = trained.config
    longest = max((len(s) for s in sessions), default=0)
    if longest <= cfg.receptive_field:  # no full window to train on: it would return the model unchanged
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"the fine-tuning data's longest run is {longest} frames, no longer than the model's receptive field "
            f"({cfg.receptive_field}): give a larger share or take it in fewer runs (--spread)",
        )
    m = trained.copy()
    if paper_epochs:
        # one chunk of RF + PAPER_BATCH - 1 frames is PAPER_BATCH overlapping windows, scored together
        chunk, batch_chunks, batch_windows = min(cfg.receptive_field + PAPER_BATCH - 1, longest), 1, PAPER_BATCH
    else:
        chunk = max(min(len(s) for s in sessions), cfg.receptive_field + 1)
        chunk, batch_chunks, batch_windows = min(512, chunk), 8, 128
    tcfg = TrainConfig(
        epochs=epochs,
        lr=lr,
        patience=patience if patience is not None else epochs + 1,
        seed=seed,
        chunk=chunk,
        batch_chunks=batch_chunks,
        batch_windows=batch_windows,
        noise_std=0.0,
        freeze_batchnorm=freeze_batchnorm,
    )
    val = m.seen(validation) if validation else []
    train_model(m.net, cfg, tcfg, m.seen(sessions), val, m.norm, progress=progress, lr=lr, film=m.film())
    return m


def finetune_curve(
    trained: TrainedModel,
    base_frames: int,
    new_train: list[Session],
    new_test: list[Session],
    fractions=(0.01, 0.02, 0.05, 0.1),
    epochs: int = 8,
    lr: float = 1e-5,
    paper_recipe: bool = True,
    pieces: int = 1,
) -> dict:
    """Error on new_test before and after fine-tuning on each share; paper_recipe: the paper's epoch
    and frozen batch norm (what makes lr 1e-5 work, docs/RESULTS.md), else the trainer's epoch;
    pieces: each share as take_fraction takes it (1: the first frames)."""
    before = float(trained.errors(new_test).mean())
    rows: list[dict] = [{"fraction": 0.0, "frames": 0, "error_deg": before}]
    available = sum(len(s) for s in new_train)
    for f in fractions:
        n = int(round(f * base_frames))
        if n > available:
            rows.append({"fraction": f, "frames": n, "error_deg": None, "note": f"only {available} frames available"})
            continue
        share = take_fraction(new_train, n, pieces)
        m = finetune(trained, share, epochs, lr, paper_epochs=paper_recipe, freeze_batchnorm=paper_recipe)
        rows.append({"fraction": f, "frames": n, "error_deg": float(m.errors(new_test).mean())})
    return {
        "before_deg": before,
        "rows": rows,
        "epochs": epochs,
        "lr": lr,
        "base_frames": base_frames,
        "paper_recipe": paper_recipe,
        "pieces": pieces,
    }


def plot_curve(curves: dict[str, dict], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for user, c in curves.items():
        pts = [(r["fraction"] * 100, r["error_deg"]) for r in c["rows"] if r["error_deg"] is not None]
        ax.plot(*zip(*pts), marker="o", label=user)
    ax.set_xlabel("fine-tuning data (% of the base training set)")
    ax.set_ylabel("mean angle error (deg)")
    ax.set_title(
        f"Fine-tuning on new users (lr {next(iter(curves.values()))['lr']:g}, "
        f"{next(iter(curves.values()))['epochs']} epochs)"
    )
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
