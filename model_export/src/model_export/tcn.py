"""The paper's TCN: per-frame 2-D conv stack (ReLU, batch norm, skip), then residual blocks of causal
dilated 1-D convolutions (kernel 10, dilations 1, 2, 4), then 10 joint angles.

Input (B, T, rows, cols) normalised pressure; output (B, T, 10): one prediction per frame, each
depending on the last `receptive_field` frames only (causal), so training runs sequence-to-sequence.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

from .config import ModelConfig

__all__ = ["TCN", "FrameEncoder", "CausalBlock"]


class FrameEncoder(nn.Module):
    """(N, rows, cols) -> (N, features). The band's 4x7 grid gets zero rows between its two bands."""

    def __init__(self, cfg: ModelConfig) -> None:
        super().__init__()
        c = cfg.conv_channels
        self.gap = cfg.band_gap_rows if cfg.grid_rows == 4 else 0
        self.conv1 = nn.Conv2d(1, c, 3, padding=1)
        self.bn1 = nn.BatchNorm2d(c)
        self.conv2 = nn.Conv2d(c, c, 3, padding=1)
        self.bn2 = nn.BatchNorm2d(c)
        self.conv3 = nn.Conv2d(c, c, 3, padding=1)
        self.bn3 = nn.BatchNorm2d(c)
        self.out_features = c * (cfg.grid_rows + self.gap) * cfg.grid_cols

    def forward(self, g: torch.Tensor) -> torch.Tensor:
        return self.maps(self.with_gap(g).unsqueeze(1))

    def with_gap(self, g: torch.Tensor) -> torch.Tensor:
        """(N, rows, cols) -> (N, rows + gap, cols): zero rows between the two bands."""
        if not self.gap:
            return g
        half = g.shape[1] // 2
        return torch.cat([g[:, :half], g.new_zeros(g.shape[0], self.gap, g.shape[2]), g[:, half:]], dim=1)

    def maps(self, x: torch.Tensor) -> torch.Tensor:
        """(N, 1, rows + gap, cols), the gap rows already in -> (N, features)."""
        x = F.relu(self.bn1(self.conv1(x)))
        x = x + F.relu(self.bn2(self.conv2(x)))
        x = x + F.relu(self.bn3(self.conv3(x)))
        return x.flatten(1)


class CausalBlock(nn.Module):
    def __init__(self, channels: int, kernel: int, dilation: int, dropout: float) -> None:
        super().__init__()
        self.pad = (kernel - 1) * dilation
        self.conv = nn.Conv1d(channels, channels, kernel, dilation=dilation)
        self.bn = nn.BatchNorm1d(channels)
        self.drop = nn.Dropout(dropout)

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # (B, C, T)
        y = self.conv(F.pad(x, (self.pad, 0)))
        return x + self.drop(F.relu(self.bn(y)))


class TCN(nn.Module):
    def __init__(self, cfg: ModelConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.encoder = FrameEncoder(cfg)
        self.proj = nn.Linear(self.encoder.out_features, cfg.tcn_channels)
        self.blocks = nn.ModuleList(CausalBlock(cfg.tcn_channels, cfg.kernel, d, cfg.dropout) for d in cfg.dilations)
        self.head = nn.Linear(cfg.tcn_channels, cfg.n_outputs)

    def features(self, x: torch.Tensor) -> torch.Tensor:
        b, t = x.shape[:2]
        return self.proj(self.encoder(x.reshape(b * t, *x.shape[2:]))).reshape(b, t, -1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = self.features(x).transpose(1, 2)
        for blk in self.blocks:
            h = blk(h)
        return self.head(h.transpose(1, 2))
