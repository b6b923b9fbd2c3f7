"""The models the generalisation ladder runs, by name (`ARCH` or `ARCH+ADAPTATION`), and how reports
name them. Importable without torch, so that building the command line stays light."""

from __future__ import annotations

from telefmg.inference.adaptations import ADAPTATIONS, adaptation

from .classical import CLASSICAL, CLASSICAL_NAMES
from .config import MODEL_KINDS

__all__ = ["NEURAL", "PLAIN", "ADAPTED", "LADDER_KINDS", "display", "runnable"]

NEURAL = ("fcnn", "tcn")
PLAIN = (*CLASSICAL, *NEURAL)
ADAPTED = (
    "ridge+donning",
    "rf+donning",
    "fcnn+donning",
    "tcn+donning",
    "tcn+adabn",
    "fcnn+film",
    "tcn+film",
    "fcnn+coral",
    "tcn+coral",
)
LADDER_KINDS = (*PLAIN, *ADAPTED)
NAMES = {**CLASSICAL_NAMES, "fcnn": "FC-NN", "tcn": "TCN"}


def display(kind: str) -> str:
    arch, _, adapt = kind.partition("+")
    title = ADAPTATIONS[adapt].title if adapt in ADAPTATIONS else adapt
    return NAMES.get(arch, arch) + (f" + {title}" if adapt else "")


def runnable(kind: str) -> bool:
    """An architecture or classical model, plain or adapted by a kind that applies to it."""
    arch, _, adapt = kind.partition("+")
    if arch not in (*MODEL_KINDS, *CLASSICAL):
        return False
    if not adapt:
        return True
    return adapt in ADAPTATIONS and (adaptation(adapt).classical or arch in MODEL_KINDS)
