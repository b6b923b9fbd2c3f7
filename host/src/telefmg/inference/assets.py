"""The models that come with the driver (`--model NAME`) and how a `--model` value becomes a file."""

from __future__ import annotations

from pathlib import Path

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["ASSETS", "default_model_path", "shipped_models", "model_file"]

ASSETS = Path(__file__).parent.parent / "assets"


def default_model_path() -> Path:
    return ASSETS / "tcn_demo.step.onnx"


def shipped_models() -> list[str]:
    """The names of the streaming models that come with the driver (`--model NAME`)."""
    return sorted(p.name.removesuffix(".step.onnx") for p in ASSETS.glob("*.step.onnx"))


def model_file(path: str | Path) -> Path:
    """A model's file: the path as given, or a shipped model's name (tcn_demo, tcn_film)."""
    if Path(path).exists():
        return Path(path)
    if str(path) in shipped_models():
        return ASSETS / f"{path}.step.onnx"
    raise TeleFMGError(
        ErrorCode.BAD_FILE,
        f"no such model {path}; give an ONNX file from `telefmg export` or a shipped model: "
        + ", ".join(shipped_models()),
    )
