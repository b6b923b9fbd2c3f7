"""Data-parallel training with PyTorch's DistributedDataParallel: gloo on CPU, NCCL on CUDA.

`train_parallel(nproc, ...)` spawns `nproc` local workers (or, started under `torchrun`, joins the
group torchrun set up, any number of nodes); each worker trains on its shard of the sessions
(`train[rank::world]`) with its share of every batch, gradients are averaged every step, and rank 0
decides early stopping for all. The trained weights come back into the caller's model through a file
that torch.load reads with weights_only=True.
"""

from __future__ import annotations

import os
import socket
import tempfile
from pathlib import Path

import torch
import torch.distributed as dist

from telefmg.errors import ErrorCode, TeleFMGError

from .config import ModelConfig, TrainConfig
from .data import Normalizer, Session

__all__ = ["train_parallel", "under_torchrun"]


def under_torchrun() -> bool:
    return "RANK" in os.environ and "WORLD_SIZE" in os.environ and not dist.is_initialized()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _backend(tcfg: TrainConfig) -> str:
    return "nccl" if tcfg.device in ("auto", "cuda") and torch.cuda.is_available() else "gloo"


def _train_here(payload: dict) -> dict:
    from .train import train_model

    world = dist.get_world_size()
    torch.set_num_threads(max(1, (os.cpu_count() or 1) // world))  # the workers share the cores
    p = payload
    return train_model(
        p["model"],
        p["cfg"],
        p["tcfg"],
        p["train"],
        p["val"],
        p["norm"],
        progress=p["progress"] and dist.get_rank() == 0,
        align_weight=p["align_weight"],
    )


def _worker(rank: int, world: int, port: int, payload: dict, out: str) -> None:
    os.environ.update({"MASTER_ADDR": "127.0.0.1", "MASTER_PORT": str(port)})
    dist.init_process_group(_backend(payload["tcfg"]), rank=rank, world_size=world)
    try:
        res = _train_here(payload)
        if rank == 0:
            torch.save({"state": payload["model"].state_dict(), "result": res}, out)
        dist.barrier()  # nobody leaves the group while another still talks to it
    finally:
        dist.destroy_process_group()


def _check(sessions: int, workers: int) -> None:
    if sessions < workers:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"--nproc {workers} needs at least {workers} training sessions (each worker trains on its own "
            f"share); there are {sessions}",
        )


def train_parallel(
    nproc: int,
    model: torch.nn.Module,
    cfg: ModelConfig,
    tcfg: TrainConfig,
    train: list[Session],
    val: list[Session],
    norm: Normalizer,
    progress: bool = True,
    align_weight: float = 0.0,
) -> dict:
    """align_weight: the feature alignment between donnings (alignment.py), inside each worker's batch."""
    payload = {"model": model, "cfg": cfg, "tcfg": tcfg, "train": train, "val": val, "norm": norm}
    payload["progress"], payload["align_weight"] = progress, align_weight
    if under_torchrun():  # this process is one rank of a group torchrun started; every rank returns
        dist.init_process_group(_backend(tcfg))
        try:
            _check(len(train), dist.get_world_size())
            return _train_here(payload)
        finally:
            dist.destroy_process_group()
    _check(len(train), nproc)
    with tempfile.TemporaryDirectory(prefix="telefmg-ddp-") as tmp:
        out = str(Path(tmp) / "rank0.pt")
        torch.multiprocessing.spawn(_worker, args=(nproc, _free_port(), payload, out), nprocs=nproc, join=True)
        saved = torch.load(out, weights_only=True)
    model.load_state_dict(saved["state"])
    model.eval()
    return saved["result"]
