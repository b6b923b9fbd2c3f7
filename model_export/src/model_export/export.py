"""ONNX export: a full-window model and a streaming step model (state as explicit inputs/outputs,
static shapes, batch 1), both taking calibrated counts and returning degrees (normalisation inside
the graph), both carrying the metadata the driver checks."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from telefmg.hand.joints import JOINT_NAMES, JOINT_UNITS
from telefmg.protocol import PROTOCOL_VERSION

from .config import ModelConfig
from .tcn import TCN, CausalBlock

__all__ = ["WindowModel", "TCNStep", "export_onnx", "metadata", "state_shapes"]

DYNAMO = True  # the default exporter now; its graph is smaller and ran faster here


class _Norm(nn.Module):
    x_mean: torch.Tensor
    x_std: torch.Tensor
    y_mean: torch.Tensor
    y_std: torch.Tensor

    def __init__(self, norm: dict, rows: int, cols: int) -> None:
        super().__init__()
        self.register_buffer("x_mean", torch.as_tensor(norm["x_mean"], dtype=torch.float32).reshape(rows, cols))
        self.register_buffer("x_std", torch.as_tensor(norm["x_std"], dtype=torch.float32).reshape(rows, cols))
        self.register_buffer("y_mean", torch.as_tensor(norm["y_mean"], dtype=torch.float32))
        self.register_buffer("y_std", torch.as_tensor(norm["y_std"], dtype=torch.float32))


class WindowModel(_Norm):
    """(1, H, rows, cols) calibrated counts -> (1, outputs) degrees at the window's last frame."""

    def __init__(self, model: nn.Module, cfg: ModelConfig, norm: dict) -> None:
        super().__init__(norm, cfg.grid_rows, cfg.grid_cols)
        self.model = model

    def forward(self, window: torch.Tensor) -> torch.Tensor:
        y = self.model((window - self.x_mean) / self.x_std)[:, -1]
        return y * self.y_std + self.y_mean


def state_shapes(cfg: ModelConfig) -> list[tuple[int, int, int]]:
    return [(1, cfg.tcn_channels, (cfg.kernel - 1) * d) for d in cfg.dilations]


class TCNStep(nn.Module):
    """One frame in, one prediction out; each causal conv keeps its last (kernel-1)*dilation inputs.
    At batch 1, ONNX Runtime's Conv on a dilated input with one output is slow, so each conv and its
    batch norm become a strided slice of its taps and one linear map; the input normalisation and the
    band gap fold into one affine map, the output scaling into the head (x 1.30 steps/s side by side,
    docs/RESULTS.md)."""

    def __init__(self, tcn: TCN, norm: dict) -> None:
        super().__init__()
        cfg = tcn.cfg
        self.tcn = tcn
        rows, cols, n = cfg.grid_rows, cfg.grid_cols, cfg.grid_rows * cfg.grid_cols
        mean = torch.as_tensor(norm["x_mean"], dtype=torch.float64).reshape(-1)
        std = torch.as_tensor(norm["x_std"], dtype=torch.float64).reshape(-1)
        # channel i -> its place on the gapped map (the encoder's own gap), normalised: map = frame @ A + b
        place = tcn.encoder.with_gap(torch.eye(n, dtype=torch.float64).reshape(n, rows, cols))
        self.map_shape = (1, 1, *place.shape[1:])
        place = place.reshape(n, -1)
        self.scatter = nn.Linear(n, place.shape[1])
        with torch.no_grad():
            self.scatter.weight.copy_((place / std[:, None]).T)
            self.scatter.bias.copy_(-(mean / std) @ place)
        self.taps = nn.ModuleList(_taps_linear(blk) for blk in tcn.blocks)  # type: ignore[arg-type]
        self.head = nn.Linear(cfg.tcn_channels, cfg.n_outputs)
        y_mean, y_std = (torch.as_tensor(norm[k], dtype=torch.float32) for k in ("y_mean", "y_std"))
        with torch.no_grad():
            self.head.weight.copy_(tcn.head.weight * y_std[:, None])
            self.head.bias.copy_(tcn.head.bias * y_std + y_mean)

    def forward(self, frame: torch.Tensor, *states: torch.Tensor):
        g = self.scatter(frame.reshape(1, -1)).reshape(self.map_shape)
        h = self.tcn.proj(self.tcn.encoder.maps(g)).unsqueeze(-1)  # (1, C, 1)
        new_states = []
        blocks: list[CausalBlock] = list(self.tcn.blocks)  # type: ignore[arg-type]  # ModuleList of CausalBlock
        for blk, taps, s in zip(blocks, self.taps, states):
            full = torch.cat([s, h], dim=2)  # (1, C, pad + 1)
            d = blk.conv.dilation[0]
            y = taps(full[:, :, ::d].reshape(1, -1))  # the conv's one output, batch norm folded in
            h = h + F.relu(y).unsqueeze(-1)
            new_states.append(full[:, :, 1:])
        return (self.head(h.reshape(1, -1)), *new_states)


def _taps_linear(blk: CausalBlock) -> nn.Linear:
    """The block's dilated conv and eval-mode batch norm at one output: a linear map of its k taps."""
    from torch.nn.utils.fusion import fuse_conv_bn_weights

    conv, bn = blk.conv, blk.bn
    assert bn.running_mean is not None and bn.running_var is not None  # always tracked
    weight, bias = fuse_conv_bn_weights(
        conv.weight, conv.bias, bn.running_mean, bn.running_var, bn.eps, bn.weight, bn.bias
    )
    lin = nn.Linear(conv.in_channels * conv.kernel_size[0], conv.out_channels)
    with torch.no_grad():
        lin.weight.copy_(weight.reshape(conv.out_channels, -1))
        lin.bias.copy_(bias)
    return lin


def metadata(
    cfg: ModelConfig, norm: dict, rate_hz: float, data_hash: str, kind: str, extra: dict | None = None
) -> dict:
    rows, cols = cfg.grid_rows, cfg.grid_cols
    return {
        "telefmg_model": kind,
        "format_version": 1,
        "architecture": cfg.kind,
        "config": cfg.as_dict(),
        "sample_rate_hz": rate_hz,
        "window": cfg.window,
        "receptive_field": cfg.receptive_field,
        "grid_rows": rows,
        "grid_cols": cols,
        "sensor_order": [{"channel": ch, "row": ch // cols, "col": ch % cols} for ch in range(rows * cols)],
        "input": "calibrated counts (raw - baseline), channel order of the device INFO sensor map",
        "joint_names": list(JOINT_NAMES[: cfg.n_outputs])
        if cfg.n_outputs == 10
        else [f"out{i}" for i in range(cfg.n_outputs)],
        "joint_units": JOINT_UNITS,
        "normalization": {k: np.asarray(v).tolist() for k, v in norm.items()},
        "normalization_in_graph": True,
        "protocol_version": PROTOCOL_VERSION,
        "training_data_sha256_16": data_hash,
        **(extra or {}),
    }


def _export(module: nn.Module, args: tuple, path: Path, inputs: list[str], outputs: list[str], meta: dict) -> None:
    import onnx

    module.eval()
    torch.onnx.export(
        module,
        args,
        str(path),
        input_names=inputs,
        output_names=outputs,
        opset_version=18,
        dynamo=DYNAMO,
        external_data=False,
    )
    m = onnx.load(str(path))
    del m.metadata_props[:]
    for k, v in meta.items():
        p = m.metadata_props.add()
        p.key, p.value = k, json.dumps(v) if not isinstance(v, str) else v
    onnx.save(m, str(path))


def export_onnx(
    model: nn.Module,
    cfg: ModelConfig,
    norm: dict,
    out_dir: str | Path,
    rate_hz: float,
    data_hash: str,
    name: str = "model",
    extra: dict | None = None,
) -> dict[str, Path]:
    """Writes <name>.window.onnx and, for the TCN, <name>.step.onnx. Returns the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = model.cpu().eval()
    paths = {}
    win = WindowModel(model, cfg, norm)
    dummy = torch.zeros(1, cfg.window, cfg.grid_rows, cfg.grid_cols)
    paths["window"] = out / f"{name}.window.onnx"
    _export(
        win, (dummy,), paths["window"], ["window"], ["angles"], metadata(cfg, norm, rate_hz, data_hash, "window", extra)
    )
    if cfg.kind == "tcn":
        assert isinstance(model, TCN)  # only the TCN has a streaming form
        step = TCNStep(model, norm)
        states = tuple(torch.zeros(s) for s in state_shapes(cfg))
        names = [f"state{i}" for i in range(len(states))]
        meta = metadata(cfg, norm, rate_hz, data_hash, "step", extra)
        meta["state_inputs"], meta["state_outputs"] = names, [f"{n}_out" for n in names]
        paths["step"] = out / f"{name}.step.onnx"
        _export(
            step,
            (torch.zeros(1, cfg.grid_rows, cfg.grid_cols), *states),
            paths["step"],
            ["frame", *names],
            ["angles", *meta["state_outputs"]],
            meta,
        )
    return paths
