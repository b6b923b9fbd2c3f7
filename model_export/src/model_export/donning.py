"""Unsupervised adaptation to a new donning of the band: how the band sits today, read from its own
unlabeled frames (no glove, no prompts).

- `DonningStats`: each cell's mean and spread over the donning's first ADAPT_S seconds (spread floored
  as the models' normaliser floors it, so a dead cell reads 0, not noise blown up).
- Donning normalisation, trained in (`adaptation = {"kind": "donning"}`): every training donning's
  frames are standardised by that donning's own first-minute statistics, so the network learns on
  inputs from which each donning's per-cell gain and offset (contact, strap tension, fat layer, where
  each FSR landed) is removed; a new donning is standardised by its own first minute the same way.
- AdaBN (Li et al. 2016; for inter-session sEMG, Du et al. 2017): a model trained as usual gets its
  input normalisation and every batch-norm layer's statistics re-estimated on the new donning's first
  minute; no weight moves.

Why not a tracker that follows the activity: the first minute's statistics are taken once and kept,
so holding a fist later cannot pull them (a running mean of |pressure| did, research/calibration_drift.py).
The live path (the driver's donning_adapt.DonningAdapter) reads the same minute as the stream comes."""

from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass

import numpy as np

from .data import Normalizer, Session, spread_floor

__all__ = ["ADAPT_S", "DonningStats", "first_frames", "donning_stats", "standardise", "standardise_sessions", "adabn"]

ADAPT_S = 60.0  # seconds of a donning's unlabeled frames the adaptation reads


@dataclass(frozen=True)
class DonningStats:
    mean: np.ndarray  # (cells,)
    std: np.ndarray  # (cells,), floored
    frames: int


def first_frames(length: int, rate_hz: float, seconds: float = ADAPT_S) -> int:
    """How many frames of a donning of `length` frames its first `seconds` are (all of it when shorter)."""
    return max(2, min(length, int(round(seconds * rate_hz))))


def donning_stats(x: np.ndarray, rate_hz: float, seconds: float = ADAPT_S) -> DonningStats:
    """The statistics of a donning's first `seconds` (all of it when shorter) of raw (T, rows, cols) frames."""
    n = first_frames(len(x), rate_hz, seconds)
    first = np.asarray(x[:n], np.float64).reshape(n, -1)
    return DonningStats(first.mean(0).astype(np.float32), spread_floor(first.std(0)).astype(np.float32), n)


def standardise(x: np.ndarray, stats: DonningStats) -> np.ndarray:
    shape = x.shape
    return ((x.reshape(*shape[:-2], -1) - stats.mean) / stats.std).reshape(shape).astype(np.float32)


def standardise_sessions(sessions: list[Session], seconds: float = ADAPT_S) -> list[Session]:
    """Each session's frames standardised by its own first `seconds` (a session is one donning)."""
    return [dataclasses.replace(s, x=standardise(s.x, donning_stats(s.x, s.rate_hz, seconds))) for s in sessions]


def adabn(net, config, norm: Normalizer, x: np.ndarray, rate_hz: float, seconds: float = ADAPT_S):
    """(network, normaliser) re-estimated on a donning's first `seconds` of raw (T, rows, cols) frames:
    the input normaliser's mean and spread from them (donning_stats), each batch-norm layer's running
    statistics from one pass over them (cumulative average, not the training momentum). The given
    network is not changed."""
    import torch

    stats = donning_stats(x, rate_hz, seconds)
    x_first = x[: stats.frames]
    new_norm = dataclasses.replace(norm, x_mean=stats.mean, x_std=stats.std)
    net = copy.deepcopy(net)
    layers = [m for m in net.modules() if isinstance(m, torch.nn.modules.batchnorm._BatchNorm)]
    if layers:
        for m in layers:
            m.reset_running_stats()
            m.momentum = None  # cumulative: every frame of the first minute counts the same
        net.train()
        for m in net.modules():  # dropout stays off: only the statistics are re-estimated
            if isinstance(m, torch.nn.Dropout):
                m.eval()
        with torch.no_grad():
            _forward_all(net, config, new_norm.x(x_first))
        net.eval()
    return net, new_norm


def _forward_all(net, config, x_norm: np.ndarray) -> None:
    import torch

    from .registry import MODE
    from .train import frame_windows

    x = torch.from_numpy(np.ascontiguousarray(x_norm))
    if MODE[config.kind] == "sequence":
        net(x[None])
    elif config.window == 1:
        net(x[:, None])
    else:
        net(frame_windows(x, config.window))
