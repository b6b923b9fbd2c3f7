"""Donning conditioning, trained in (`adaptation = {"kind": "film"}`): the network reads each donning
standardised by its own first minute and re-scaled per cell by a conditioner that looks at a summary
of that minute (telefmg.inference.film: levels, spreads, quantiles, neighbour correlations).

Training keeps the summary honest: each training chunk or window is augmented (the band's physics,
augment.py) together with a subsample of its donning's first minute, as one donning, and the summary
and the standardisation are taken from that augmented minute - so the conditioner learns from as many
donnings as the augmentation makes, not from the 14 it was given. The conditioner starts at zero (gain
1, offset 0): a fresh conditioned model is the per-donning standardisation, and training moves it only
where the summary helps."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from telefmg.inference.film import LOG_GAIN_BOUND, OFFSET_BOUND, donning_summary, first_minute_moments, summary_size

from .data import Normalizer, Session
from .donning import first_frames

__all__ = ["Conditioner", "FilmInputs", "FIRST_MINUTE_SAMPLES"]

FIRST_MINUTE_SAMPLES = 240  # frames of the first minute a training sample's summary reads, evenly spaced
HIDDEN = 64


class Conditioner(nn.Module):
    """summary -> (gain, offset) per cell; the summary standardised by the training donnings' own."""

    summary_mean: torch.Tensor
    summary_std: torch.Tensor

    def __init__(self, rows: int, cols: int) -> None:
        super().__init__()
        self.rows, self.cols = rows, cols
        size = summary_size(rows, cols)
        self.register_buffer("summary_mean", torch.zeros(size))
        self.register_buffer("summary_std", torch.ones(size))
        self.hidden = nn.Linear(size, HIDDEN)
        self.out = nn.Linear(HIDDEN, 2 * rows * cols)
        nn.init.zeros_(self.out.weight)
        nn.init.zeros_(self.out.bias)

    @classmethod
    def restored(cls, rows: int, cols: int, state: dict) -> Conditioner:
        """A conditioner from a checkpoint's state_dict."""
        cond = cls(rows, cols)
        cond.load_state_dict(state)
        return cond

    def fit_summary_scale(self, summaries: np.ndarray) -> None:
        """The training donnings' summaries set the features' scale (spread floored: few donnings)."""
        std = summaries.std(0)
        self.summary_mean.copy_(torch.as_tensor(summaries.mean(0), dtype=torch.float32))
        self.summary_std.copy_(torch.as_tensor(np.maximum(std, max(float(np.median(std)), 1e-3)), dtype=torch.float32))

    def forward(self, summary: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        s = (summary - self.summary_mean) / self.summary_std
        out = self.out(torch.relu(self.hidden(s)))
        cells = self.rows * self.cols
        return torch.exp(LOG_GAIN_BOUND * torch.tanh(out[..., :cells])), OFFSET_BOUND * torch.tanh(out[..., cells:])

    def as_metadata(self) -> dict:
        """The weights for the host (telefmg.inference.film.film_affine), as plain lists."""
        return {
            "summary_mean": self.summary_mean.tolist(),
            "summary_std": self.summary_std.tolist(),
            "w1": self.hidden.weight.detach().tolist(),
            "b1": self.hidden.bias.detach().tolist(),
            "w2": self.out.weight.detach().tolist(),
            "b2": self.out.bias.detach().tolist(),
        }


class FilmInputs:
    """The conditioned inputs of a donning (prediction, validation) and of a training batch."""

    def __init__(self, conditioner: Conditioner, norm: Normalizer, seconds: float) -> None:
        self.conditioner, self.norm, self.seconds = conditioner, norm, seconds
        self.first: list[torch.Tensor] = []

    def fit(self, sessions: list[Session]) -> None:
        """The summary scale from the training donnings' first minutes."""
        summaries = [self._summary(self.norm.x(s.x[: first_frames(len(s), s.rate_hz, self.seconds)])) for s in sessions]
        self.conditioner.fit_summary_scale(np.stack(summaries))

    def bind(self, sessions: list[Session], device: torch.device) -> None:
        """Each training session's first-minute subsample, in the order Prepared holds them."""
        self.first = []
        for s in sessions:  # the same count from each, however long its minute is (rate, length)
            n = first_frames(len(s), s.rate_hz, self.seconds)
            pick = np.linspace(0, n - 1, FIRST_MINUTE_SAMPLES).round().astype(int)
            self.first.append(torch.from_numpy(self.norm.x(s.x[pick])).to(device))

    def _summary(self, u: np.ndarray) -> np.ndarray:
        return donning_summary(u.reshape(*u.shape[:-2], -1), self.conditioner.rows, self.conditioner.cols)

    def _apply(self, x: torch.Tensor, first: torch.Tensor) -> torch.Tensor:
        """x (B, T, rows, cols) and first (B, M, rows, cols), normalised -> conditioned x."""
        flat_first = first.detach().cpu().numpy().reshape(*first.shape[:2], -1)
        mean, std = first_minute_moments(flat_first)
        summary = donning_summary(flat_first, self.conditioner.rows, self.conditioner.cols, (mean, std))
        gain, offset = self.conditioner(torch.as_tensor(summary, dtype=x.dtype, device=x.device))
        shape = (len(x), 1, *x.shape[2:])  # one value per sample and cell, for every frame
        as_grid = lambda v: torch.as_tensor(v, dtype=x.dtype, device=x.device).reshape(shape)  # noqa: E731
        return (x - as_grid(mean)) / as_grid(std) * gain.reshape(shape) + offset.reshape(shape)

    def batch(self, xb: torch.Tensor, index: np.ndarray, augment) -> torch.Tensor:
        """A training batch (normalised) of sessions `index`: augmented with its first minutes as one
        donning each (`augment`: Prepared.augmented with its generator), then conditioned."""
        first = torch.stack([self.first[i] for i in index])
        both = augment(torch.cat([first, xb], 1))
        return self._apply(both[:, len(first[0]) :], both[:, : len(first[0])])

    @torch.no_grad()
    def donning(self, x: np.ndarray, rate_hz: float) -> np.ndarray:
        """Raw (T, rows, cols) frames of one donning -> the network's inputs, read from its first minute."""
        device = self.conditioner.summary_mean.device
        u = torch.from_numpy(self.norm.x(x)).to(device)
        n = first_frames(len(x), rate_hz, self.seconds)
        return self._apply(u[None], u[None, :n])[0].cpu().numpy()
