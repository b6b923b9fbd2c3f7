"""Feature alignment between donnings, trained in (`adaptation = {"kind": "coral"}`): each training
batch holds ALIGN_GROUPS donnings in equal shares, and besides the angle loss the network pays for
how much the features its head reads differ between them - their means and covariances (CORAL, Sun &
Saenko 2016, with the means as a linear MMD) - so that the features stop carrying the donning. The
protocol is the same in every training donning, so what the donnings' features should share is known.
No weight or statistic changes at run time: a model so trained runs as a plain one."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

__all__ = ["ALIGN_GROUPS", "ALIGN_WEIGHT", "FeatureAlignment", "coral"]

ALIGN_GROUPS = 4  # donnings per training batch
ALIGN_WEIGHT = 1.0  # the alignment loss beside the angle loss (normalised units)


def coral(features: torch.Tensor, groups: torch.Tensor) -> torch.Tensor:
    """(N, d) features of samples from `groups` (N,) -> mean over groups of the squared distance of the
    group's mean and covariance from the average group's, per feature (scale-free in d)."""
    labels = torch.unique(groups)
    if len(labels) < 2:
        return features.new_zeros(())
    means, covs = [], []
    for g in labels:
        f = features[groups == g]
        mu = f.mean(0)
        c = f - mu
        means.append(mu)
        covs.append(c.T @ c / max(len(f) - 1, 1))
    m, cv = torch.stack(means), torch.stack(covs)
    d = features.shape[1]
    mean_term = ((m - m.mean(0)) ** 2).sum(1).mean() / d
    cov_term = ((cv - cv.mean(0)) ** 2).sum((1, 2)).mean() / (d * d)
    return mean_term + cov_term


def head_layer(model: nn.Module) -> nn.Linear:
    """The last linear layer: its input is the representation the angles are read from."""
    layers = [m for m in model.modules() if isinstance(m, nn.Linear)]
    if not layers:
        raise ValueError(f"{type(model).__name__} has no linear head to align the features of")
    return layers[-1]


class FeatureAlignment:
    """Captures the head's input on every forward pass; `loss` aligns it across a batch's donnings."""

    def __init__(self, model: nn.Module, weight: float = ALIGN_WEIGHT) -> None:
        self.weight = weight
        self.features: torch.Tensor | None = None
        self.handle = head_layer(model).register_forward_pre_hook(self._keep)

    def _keep(self, _module, args) -> None:
        self.features = args[0]

    def loss(self, index: np.ndarray, warm: int = 0) -> torch.Tensor:
        """The last forward's features (B, [T,] d) of samples from sessions `index` (B,); a sequence's
        first `warm` steps (before its receptive field is full) left out."""
        f = self.features
        assert f is not None, "a forward pass first"
        groups = torch.as_tensor(index, device=f.device)
        if f.dim() == 3:
            f = f[:, warm:]
            groups = groups[:, None].expand(-1, f.shape[1]).reshape(-1)
            f = f.reshape(-1, f.shape[-1])
        return coral(f, groups)

    def close(self) -> None:
        self.handle.remove()
