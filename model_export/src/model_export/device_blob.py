"""`telefmg export --on-device`: a TCN's streaming step as the model blob the band runs itself
(protocol/PROTOCOL.md, "Model blob"), from a trained model (.pt) or its step model (.step.onnx)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from telefmg.inference import adaptation_of
from telefmg.protocol.model_blob import WEIGHT_TYPES, BlobError, BlobShape, pack_blob

__all__ = ["DEFAULT_WEIGHTS", "WEIGHT_TYPES", "blob_from_model", "blob_from_step_onnx", "write_device_blob"]

# int8 by default: a quarter of the size (the Teensy's 384 KB upload area holds it; float32 of the
# shipped model is 600 KB) and fewer instructions a step, 0.42 deg from float32 on the shipped model
DEFAULT_WEIGHTS = "int8"


def _shape(cfg: dict, rate_hz: float, weights: str) -> BlobShape:
    rows, cols = int(cfg["grid_rows"]), int(cfg["grid_cols"])
    return BlobShape(
        rows=rows,
        cols=cols,
        gap_rows=int(cfg.get("band_gap_rows", 0)) if rows == 4 else 0,
        conv_channels=int(cfg["conv_channels"]),
        tcn_channels=int(cfg["tcn_channels"]),
        kernel=int(cfg["kernel"]),
        dilations=tuple(int(d) for d in cfg["dilations"]),
        outputs=int(cfg["n_outputs"]),
        rate_hz=float(rate_hz),
        weight_type=weights,
    )


def _arrays(shape: BlobShape, p: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Step-model parameters (the names of NAME.step.onnx, batch norm folded) -> the blob's arrays."""
    n, cols = shape.inputs, shape.cols
    scatter_w, scatter_b = p["scatter.weight"], p["scatter.bias"]  # (map cells, inputs): one entry a column
    scale, offset = np.empty(n, np.float32), np.empty(n, np.float32)
    for i in range(n):
        r = i // cols
        at = (r + shape.gap_rows if shape.gap_rows and r >= shape.rows // 2 else r) * cols + i % cols
        if np.count_nonzero(scatter_w[:, i]) != 1 or scatter_w[at, i] == 0:
            raise BlobError(f"input {i} is not placed where the band's grid puts it: not a TeleFMG step model")
        scale[i], offset[i] = scatter_w[at, i], scatter_b[at]
    out = {"in_scale": scale, "in_offset": offset}
    for i in (1, 2, 3):
        out[f"conv{i}.weight"] = p[f"tcn.encoder.conv{i}.weight"]
        out[f"conv{i}.bias"] = p[f"tcn.encoder.conv{i}.bias"]
    out["proj.weight"], out["proj.bias"] = p["tcn.proj.weight"], p["tcn.proj.bias"]
    cc, k = shape.tcn_channels, shape.kernel
    for b in range(len(shape.dilations)):
        w = p[f"taps.{b}.weight"].reshape(cc, cc, k)  # output, input channel, tap -> output, tap, input
        out[f"taps{b}.weight"] = np.ascontiguousarray(w.transpose(0, 2, 1))
        out[f"taps{b}.bias"] = p[f"taps.{b}.bias"]
    out["head.weight"], out["head.bias"] = p["head.weight"], p["head.bias"]
    return out


def blob_from_model(model, weights: str = DEFAULT_WEIGHTS) -> bytes:
    """A TrainedModel (TCN, no per-donning adaptation) -> blob bytes (weights: float32 or int8)."""
    import torch
    from torch.nn.utils.fusion import fuse_conv_bn_weights

    from .export import TCNStep

    if model.config.kind != "tcn":
        raise BlobError(f"the band runs the TCN's streaming step only; this model is a {model.config.kind}")
    if not model.adapts_by.on_band:
        raise BlobError(
            "the model adapts to each donning on the host; the band does not yet: train one with --adapt none"
        )
    step = TCNStep(model.net.cpu().eval(), model.norm.as_dict()).eval()
    params = {k: v.detach().numpy() for k, v in step.state_dict().items()}
    enc = model.net.encoder
    with torch.no_grad():
        for i in (1, 2, 3):
            conv, bn = getattr(enc, f"conv{i}"), getattr(enc, f"bn{i}")
            w, b = fuse_conv_bn_weights(
                conv.weight, conv.bias, bn.running_mean, bn.running_var, bn.eps, bn.weight, bn.bias
            )
            params[f"tcn.encoder.conv{i}.weight"], params[f"tcn.encoder.conv{i}.bias"] = w.numpy(), b.numpy()
    shape = _shape(model.config.as_dict(), model.rate_hz, weights)
    return pack_blob(shape, _arrays(shape, params))


def blob_from_step_onnx(path: str | Path, weights: str = DEFAULT_WEIGHTS) -> bytes:
    """NAME.step.onnx (as `telefmg export` writes it) -> blob bytes."""
    import onnx
    from onnx import numpy_helper

    m = onnx.load(str(path))
    meta = {p.key: p.value for p in m.metadata_props}
    if meta.get("telefmg_model") != "step":
        raise BlobError("not a TeleFMG streaming step model (NAME.step.onnx from telefmg export, or the .pt)")
    if not adaptation_of(json.loads(meta.get("adaptation", "null"))).on_band:
        raise BlobError(
            "the model adapts to each donning on the host; the band does not yet: train one with --adapt none"
        )
    if any(n.op_type == "BatchNormalization" for n in m.graph.node):
        raise BlobError("its batch norms are not folded into the convolutions; export it again with this version")
    params = {i.name: numpy_helper.to_array(i) for i in m.graph.initializer}
    shape = _shape(json.loads(meta["config"]), float(meta["sample_rate_hz"]), weights)
    return pack_blob(shape, _arrays(shape, params))


def write_device_blob(source: str | Path, out: str | Path, weights: str = DEFAULT_WEIGHTS) -> dict:
    """Writes the blob from a .pt or a .step.onnx; returns what it wrote. A model the band cannot run
    is refused with the reason (TeleFMGError), before anything is written."""
    from telefmg.errors import ErrorCode, TeleFMGError
    from telefmg.protocol.model_blob import parse_blob

    src = Path(source)
    if not src.is_file():
        raise TeleFMGError(
            ErrorCode.BAD_FILE, f"{src}: no such model file (a .pt from telefmg train, or NAME.step.onnx)"
        )
    try:
        if src.name.endswith(".onnx"):
            data = blob_from_step_onnx(src, weights)
        else:
            from .trained import TrainedModel

            data = blob_from_model(TrainedModel.load(src), weights)
    except BlobError as e:
        raise TeleFMGError(ErrorCode.MODEL_MISMATCH, f"{src}: {e}") from None
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)
    shape, _ = parse_blob(data)
    return {
        "blob": str(out),
        "bytes": len(data),
        "model_id": f"{shape.model_id:08x}",
        "rate_hz": shape.rate_hz,
        "weights": shape.weight_type,
    }
