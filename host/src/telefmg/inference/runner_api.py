"""The shape every runner shares (a `typing.Protocol`): what infer, teleop and the view call on a model
that steps frame by frame, whether it is the ONNX step or window runner or a donning adapter round one."""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

__all__ = ["Runner"]


class Runner(Protocol):
    """What steps a model frame by frame: StepRunner, WindowRunner and the donning adapters around them."""

    meta: dict[str, Any]

    @property
    def warming_up(self) -> bool: ...

    def reset(self) -> None: ...

    def step(self, frame: np.ndarray) -> np.ndarray: ...
