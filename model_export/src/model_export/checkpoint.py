"""A TrainedModel on disk: one torch file of tensors and plain values (its format name, the network's
config and weights, the normalisation, the conditioner, the provenance), loaded with weights_only so no
pickled code ever runs."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch

from telefmg.errors import ErrorCode, TeleFMGError

from .conditioning import Conditioner
from .config import ModelConfig
from .data import Normalizer
from .registry import build_model

if TYPE_CHECKING:
    from .trained import TrainedModel

__all__ = ["FORMAT", "save_checkpoint", "load_checkpoint"]

FORMAT = "telefmg-model"


def save_checkpoint(model: TrainedModel, path: str | Path) -> Path:
    meta = dict(model.meta)
    if model.calibration is not None:
        meta["calibration"] = model.calibration
    if model.adaptation is not None:
        meta["adaptation"] = model.adaptation
    torch.save(
        {
            "format": FORMAT,
            "version": 1,
            "config": model.config.as_dict(),
            "state_dict": model.net.state_dict(),
            "norm": {k: torch.as_tensor(v) for k, v in model.norm.as_dict().items()},
            **({"conditioner": model.conditioner.state_dict()} if model.conditioner is not None else {}),
            "meta": meta,
        },
        path,
    )
    return Path(path)


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """The fields of the TrainedModel saved at path (TrainedModel(**fields))."""
    try:
        ck = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"no such model {path}") from None
    except Exception as e:
        raise TeleFMGError(
            ErrorCode.BAD_FILE,
            f"{path} is not a TeleFMG model ({type(e).__name__}); make one with `telefmg train`",
        ) from None
    if not isinstance(ck, dict) or ck.get("format") != FORMAT:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{path} is not a TeleFMG model; make one with `telefmg train`")
    cfg = ModelConfig.from_dict(ck["config"])
    net = build_model(cfg)
    net.load_state_dict(ck["state_dict"])
    net.eval()
    meta = dict(ck.get("meta", {}))
    calibration = meta.pop("calibration", None)
    adaptation = meta.pop("adaptation", None)
    norm = Normalizer.from_dict({k: v.numpy() for k, v in ck["norm"].items()})
    conditioner = Conditioner.restored(cfg.grid_rows, cfg.grid_cols, ck["conditioner"]) if "conditioner" in ck else None
    return {
        "net": net,
        "config": cfg,
        "norm": norm,
        "meta": meta,
        "calibration": calibration,
        "adaptation": adaptation,
        "conditioner": conditioner,
    }
