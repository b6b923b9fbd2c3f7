"""The models' `telefmg` subcommands, one module per group, each with its own `register(sub)`:
training (train, finetune, export), evaluation (evaluate, benchmark, importance, external-check),
calibration (calibrate). The entry point `telefmg.cli` -> `model_export.cli:register` adds them all."""

from __future__ import annotations

from . import calibration, evaluation, training

__all__ = ["register", "GROUPS"]

GROUPS = (training, evaluation, calibration)


def register(sub) -> None:
    for group in GROUPS:
        group.register(sub)
