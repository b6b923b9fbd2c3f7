"""Architectures -> classes, how each is trained and run (window or sequence), and their default sizes."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import torch

from telefmg.errors import ErrorCode, TeleFMGError

from .baselines import CNN, FCNN, FCNN5, LSTMNet, TransformerNet
from .config import ModelConfig
from .tcn import TCN

__all__ = ["build_model", "MODE", "default_config", "shipped_checkpoint"]

CLASSES = {"tcn": TCN, "fcnn": FCNN, "fcnn5": FCNN5, "cnn": CNN, "lstm": LSTMNet, "transformer": TransformerNet}
# sequence: causal over any length, trained on long chunks; window: sees the last H frames.
MODE = {
    "tcn": "sequence",
    "lstm": "sequence",
    "transformer": "window",
    "fcnn": "window",
    "fcnn5": "window",
    "cnn": "window",
}


def shipped_checkpoint() -> Path:
    """The demo TCN's checkpoint shipped with this package (`make model` rebuilds it)."""
    return Path(str(resources.files("model_export") / "assets" / "tcn_demo.pt"))


def default_config(kind: str, rows: int = 4, cols: int = 7, n_outputs: int = 10, window: int = 60) -> ModelConfig:
    if kind not in CLASSES:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"unknown architecture {kind!r}; choose one of {', '.join(CLASSES)}")
    cfg = ModelConfig(kind=kind, grid_rows=rows, grid_cols=cols, n_outputs=n_outputs, window=window)
    if kind in ("fcnn", "fcnn5", "cnn"):
        cfg.window = 1
    if kind == "tcn":
        cfg.window = cfg.receptive_field  # 64: the streaming step model equals the window model exactly
    return cfg


def build_model(cfg: ModelConfig, seed: int | None = None) -> torch.nn.Module:
    """A fresh model; with a seed its initial weights are reproducible."""
    if seed is not None:
        torch.manual_seed(seed)
    return CLASSES[cfg.kind](cfg)
