"""Training: sequence-to-sequence on long chunks for causal models (overlapping windows share compute,
loss counted after the receptive-field warm-up), windows for the others; seeded, early stopping on
validation sessions, a progress bar; CPU here, CUDA where present."""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from types import SimpleNamespace

import numpy as np
import torch
from torch import nn

from .alignment import ALIGN_GROUPS, FeatureAlignment
from .augment import Augment, augment_batch
from .config import ModelConfig, TrainConfig
from .data import Normalizer, Session
from .registry import MODE

__all__ = ["train_model", "predict", "frame_windows", "pick_device", "seed_everything", "Prepared", "lead_labels"]


def pick_device(name: str = "auto") -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


def seed_everything(seed: int) -> None:
    torch.manual_seed(seed)
    np.random.seed(seed)
    torch.use_deterministic_algorithms(True, warn_only=True)


class Prepared:
    """Normalised sessions as tensors plus a sampler of chunks or windows."""

    def __init__(self, sessions: list[Session], norm: Normalizer, device: torch.device) -> None:
        self.x = [torch.from_numpy(norm.x(s.x)).to(device) for s in sessions]
        self.y = [torch.from_numpy(norm.y(s.y)).to(device) for s in sessions]
        self.lengths = np.array([len(s) for s in sessions])
        self.device = device
        self.x_mean = torch.from_numpy(np.asarray(norm.x_mean, np.float32)).to(device)
        self.x_std = torch.from_numpy(np.asarray(norm.x_std, np.float32)).to(device)

    def augmented(self, xb: torch.Tensor, aug: Augment, gen: torch.Generator) -> torch.Tensor:
        """A normalised batch as other donnings would have given it (augment.py), normalised again."""
        if not aug.active:
            return xb
        shape = xb.shape
        raw = (xb.reshape(*shape[:-2], -1) * self.x_std + self.x_mean).reshape(shape)
        raw = augment_batch(raw, aug, self.x_std, gen)
        return ((raw.reshape(*shape[:-2], -1) - self.x_mean) / self.x_std).reshape(shape)

    @property
    def frames(self) -> int:
        return int(self.lengths.sum())

    def sessions_for(self, rng, batch: int, groups: int = 0) -> np.ndarray:
        """Which session each sample of a batch comes from: in proportion to length, or, with groups,
        `groups` sessions of equal share (feature alignment compares donnings inside one batch)."""
        p = self.lengths / self.lengths.sum()
        if groups < 2 or len(self.x) < 2:
            idx = rng.choice(len(self.x), size=batch, p=p)
        else:
            chosen = rng.choice(len(self.x), size=min(groups, len(self.x)), replace=False, p=p)
            idx = np.resize(np.repeat(chosen, -(-batch // len(chosen))), batch)
        self.last_index = idx
        return idx

    def chunks(self, rng, batch: int, length: int, groups: int = 0):
        length = int(min(length, self.lengths.min()))
        idx = self.sessions_for(rng, batch, groups)
        starts = [int(rng.integers(0, self.lengths[i] - length + 1)) for i in idx]
        xb = torch.stack([self.x[i][s : s + length] for i, s in zip(idx, starts)])
        yb = torch.stack([self.y[i][s : s + length] for i, s in zip(idx, starts)])
        return xb, yb

    def windows(self, rng, batch: int, window: int, groups: int = 0):
        idx = self.sessions_for(rng, batch, groups)
        ends = [int(rng.integers(window - 1, self.lengths[i])) for i in idx]
        xb = torch.stack([self.x[i][e - window + 1 : e + 1] for i, e in zip(idx, ends)])
        yb = torch.stack([self.y[i][e] for i, e in zip(idx, ends)])
        return xb, yb


def _step_loss(
    model, cfg: ModelConfig, tcfg: TrainConfig, data: Prepared, rng, loss_fn, aug, gen, extras
) -> torch.Tensor:
    film, align = extras.film, extras.align
    groups = ALIGN_GROUPS if align is not None else 0

    def inputs(xb: torch.Tensor) -> torch.Tensor:
        if film is not None:  # augmented with its donning's first minute, then conditioned
            xb = film.batch(xb, data.last_index, lambda b: data.augmented(b, aug, gen))
        else:
            xb = data.augmented(xb, aug, gen)
        return xb + tcfg.noise_std * torch.randn_like(xb) if tcfg.noise_std else xb

    if MODE[cfg.kind] == "sequence":
        xb, yb = data.chunks(rng, tcfg.batch_chunks, tcfg.chunk, groups)
        warm = cfg.receptive_field - 1
        loss = loss_fn(model(inputs(xb))[:, warm:], yb[:, warm:])  # a label left out (NaN) counts for nothing
    else:
        xb, yb = data.windows(rng, tcfg.batch_windows, cfg.window, groups)
        warm = 0
        loss = loss_fn(model(inputs(xb))[:, -1], yb)
    if align is not None:
        loss = loss + align.weight * align.loss(data.last_index, warm)
    return loss


def masked_mse(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean squared error over the labelled entries: a NaN label is a frame held out of training (a
    random frame split, ladder.py) whose input the model still sees."""
    keep = torch.isfinite(target)
    if bool(keep.all()):
        return torch.mean((pred - target) ** 2)
    return torch.mean((pred - torch.nan_to_num(target))[keep] ** 2)


def steps_per_epoch(cfg: ModelConfig, tcfg: TrainConfig, frames: int) -> int:
    if MODE[cfg.kind] == "sequence":
        per = tcfg.batch_chunks * max(tcfg.chunk - cfg.receptive_field + 1, 1)
    else:
        per = tcfg.batch_windows
    steps = math.ceil(frames / per)
    return min(steps, tcfg.max_steps_per_epoch) if tcfg.max_steps_per_epoch else steps


def frame_windows(x: torch.Tensor, h: int) -> torch.Tensor:
    """(T, rows, cols) -> (T, h, rows, cols): frame t's window of the h frames up to it, the first
    frame repeated before the start."""
    padded = torch.cat([x[:1].expand(h - 1, *x.shape[1:]), x])
    return padded.unfold(0, h, 1).permute(0, 3, 1, 2)


@torch.no_grad()
def predict(model: nn.Module, cfg: ModelConfig, x_norm: np.ndarray, device=None, batch: int = 1024) -> np.ndarray:
    """Normalised (T, rows, cols) -> normalised (T, outputs); frame t uses frames <= t only."""
    device = device or next(model.parameters()).device
    model.eval()
    x = torch.from_numpy(np.ascontiguousarray(x_norm)).to(device)
    if MODE[cfg.kind] == "sequence":
        return model(x[None])[0].cpu().numpy()
    h = cfg.window
    if h == 1:
        outs = [model(x[i : i + batch, None])[:, 0] for i in range(0, len(x), batch)]
        return torch.cat(outs).cpu().numpy()
    win = frame_windows(x, h)
    outs = [model(win[i : i + batch])[:, -1] for i in range(0, len(win), batch)]
    return torch.cat(outs).cpu().numpy()


def lead_labels(sessions: list[Session], lead_s: float) -> list[Session]:
    """Each frame paired with the label lead_s later: a model trained so answers for the hand's pose now
    where the glove reports it late (its sensors' filter and play)."""
    out = []
    for s in sessions:
        k = int(round(lead_s * s.rate_hz))
        out.append(dataclasses.replace(s, x=s.x[:-k], y=s.y[k:], t_s=None if s.t_s is None else s.t_s[:-k]) if k else s)
    return out


def _val_loss(model, cfg, sessions: list[Session], norm: Normalizer, device, film=None) -> float:
    errs = []
    for s in sessions:
        p = predict(model, cfg, film.donning(s.x, s.rate_hz) if film is not None else norm.x(s.x), device)
        skip = min(64, len(s) // 4)  # the warm-up; a short session (real data at 9 Hz) keeps 3/4 of itself
        errs.append(np.nanmean((p[skip:] - norm.y(s.y)[skip:]) ** 2))
    return float(np.mean(errs))


def train_model(
    model: nn.Module,
    cfg: ModelConfig,
    tcfg: TrainConfig,
    train: list[Session],
    val_sessions: list[Session],
    norm: Normalizer,
    progress: bool = True,
    lr: float | None = None,
    film=None,
    align_weight: float = 0.0,
) -> dict:
    """Trains `model` in place, early-stopping on the validation sessions; film (conditioning.FilmInputs)
    conditions every input on its donning's first minute and trains its conditioner too; align_weight
    adds the feature alignment between donnings (alignment.py)."""
    parallel = torch.distributed.is_available() and torch.distributed.is_initialized()
    rank, world = (torch.distributed.get_rank(), torch.distributed.get_world_size()) if parallel else (0, 1)
    seed_everything(tcfg.seed + rank)  # each worker its own batches and noise; DDP keeps the weights equal
    if tcfg.threads:
        torch.set_num_threads(tcfg.threads)
    device = pick_device(tcfg.device)
    if parallel and device.type == "cuda":
        device = torch.device("cuda", rank % torch.cuda.device_count())
    model.to(device)
    train, val_sessions = lead_labels(train, tcfg.label_lead_s), lead_labels(val_sessions, tcfg.label_lead_s)
    data = Prepared(train[rank::world], norm, device)  # under DDP each worker has its shard of sessions
    net = nn.parallel.DistributedDataParallel(model) if parallel else model
    params = list(model.parameters())
    if film is not None:
        film.conditioner.to(device)
        film.bind(train[rank::world], device)
        params += list(film.conditioner.parameters())
    opt = torch.optim.AdamW(params, lr=lr or tcfg.lr, weight_decay=tcfg.weight_decay)
    extras = SimpleNamespace(film=film, align=FeatureAlignment(model, align_weight) if align_weight else None)
    snapshot = lambda: copy.deepcopy((model.state_dict(), film.conditioner.state_dict() if film else None))  # noqa: E731
    loss_fn = masked_mse
    rng = np.random.default_rng(tcfg.seed + rank)
    aug, gen = Augment.from_dict(tcfg.augment), torch.Generator().manual_seed(tcfg.seed + rank)
    steps = steps_per_epoch(cfg, tcfg, sum(len(s) for s in train))
    if parallel:  # the global batch and the steps of one process: each worker takes its share of a batch
        tcfg = dataclasses.replace(
            tcfg,
            batch_windows=math.ceil(tcfg.batch_windows / world),
            batch_chunks=math.ceil(tcfg.batch_chunks / world),
        )
    best, best_state, bad, history = math.inf, snapshot(), 0, []
    bar = None
    done_steps = 0
    if progress:  # a bar on a terminal, a plain line every few seconds in a log or a pipe
        from telefmg.progress import Progress

        bar = Progress(tcfg.epochs * steps, f"train {cfg.kind}", unit="step")
    for epoch in range(tcfg.epochs):
        model.train()
        if tcfg.freeze_batchnorm:
            for layer in model.modules():
                if isinstance(layer, nn.modules.batchnorm._BatchNorm):
                    layer.eval()
        t0, total = time.perf_counter(), 0.0
        for _ in range(steps):
            loss = _step_loss(net, cfg, tcfg, data, rng, loss_fn, aug, gen, extras)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            total += loss.item()
            done_steps += 1
            if bar is not None:
                bar.update_to(done_steps)
        val = _val_loss(model, cfg, val_sessions, norm, device, film) if val_sessions else total / steps
        if parallel:  # rank 0's figure decides for every worker, so all stop at the same epoch
            shared = torch.tensor([val], dtype=torch.float64, device=device)
            torch.distributed.broadcast(shared, 0)
            val = float(shared.item())
        history.append(
            {"epoch": epoch, "train_loss": total / steps, "val_loss": val, "seconds": time.perf_counter() - t0}
        )
        if val < best - 1e-5:
            best, best_state, bad = val, snapshot(), 0
        else:
            bad += 1
            if bad >= tcfg.patience:
                break
    if bar is not None:
        bar.close()
    model.load_state_dict(best_state[0])
    if film is not None:
        film.conditioner.load_state_dict(best_state[1])
    if extras.align is not None:
        extras.align.close()
    model.eval()
    return {"history": history, "best_val_loss": best, "steps_per_epoch": steps, "device": str(device)}
