"""Permutation feature importance per sensor: E_i = (e_i - e) / e x 100 %, where e_i is the error
with sensor i's values shuffled in time (breaking its link to the angles, keeping its distribution)."""

from __future__ import annotations

import numpy as np

from .data import Session
from .trained import TrainedModel

__all__ = ["permutation_importance", "importance_heatmap"]


def permutation_importance(model: TrainedModel, sessions: list[Session], seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    base = model.errors(sessions).mean()
    rows, cols = model.config.grid_rows, model.config.grid_cols
    out = np.zeros(rows * cols)
    for ch in range(rows * cols):
        r, c = divmod(ch, cols)
        shuffled = []
        for s in sessions:
            x = s.x.copy()
            x[:, r, c] = x[rng.permutation(len(x)), r, c]
            shuffled.append(Session(s.name, s.user, x, s.y, s.rate_hz))
        out[ch] = (model.errors(shuffled).mean() - base) / base * 100.0
    return out.reshape(rows, cols)


def importance_heatmap(imp: np.ndarray, path: str, title: str = "Permutation importance (%)") -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6))
    im = ax.imshow(imp, cmap="magma")
    for (r, c), v in np.ndenumerate(imp):
        ax.text(
            c, r, f"{v:.0f}", ha="center", va="center", color="white" if v < imp.max() * 0.6 else "black", fontsize=8
        )
    if imp.shape[0] == 4:
        ax.set_yticks(range(4), ["upper r0", "upper r1", "lower r0", "lower r1"])
        ax.axhline(1.5, color="cyan", lw=2)
    ax.set_xticks(range(imp.shape[1]))
    ax.set_xlabel("sensor around the forearm")
    ax.set_title(title)
    fig.colorbar(im, ax=ax, shrink=0.8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
