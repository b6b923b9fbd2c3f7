"""How a model adapts to each new donning, one registered object a kind: what it needs at run time and
what can take it (the band, a glove-free calibration, fine-tuning). Every place that asks reads these
objects; nothing compares kind names. Importable without torch or onnxruntime."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["Adaptation", "ADAPTATIONS", "adaptation", "adaptation_of", "NONE"]

LiveRunner = Literal["plain", "donning", "film"] | None


@dataclass(frozen=True)
class Adaptation:
    name: str  # as in a model's metadata: {"kind": name, "seconds": 60}
    title: str  # as reports name it
    # what runs it live: "plain" (nothing to do at run time), "donning" / "film" (the host reads the
    # donning's first minute, donning.py / film.py), None (it needs torch at run time)
    live: LiveRunner
    on_band: bool  # the band's own interpreter runs it (it needs nothing at run time)
    calibratable: bool  # `telefmg calibrate` (prompts, no glove) can adapt it to a person
    finetunable: bool  # `telefmg finetune` can go on training it
    classical: bool  # applies to the classical models too, not only to the networks
    data_parallel: bool = True  # trains under `telefmg train --nproc N`
    # how training sees it
    standardises_donning: bool = False  # each donning standardised by its own first minute
    conditioned: bool = False  # a conditioner reads the first minute (FiLM)
    aligned: bool = False  # features aligned between donnings in training (CORAL)
    batch_norm_adapted: bool = False  # batch-norm statistics re-estimated on the first minute (AdaBN)

    @property
    def reads_first_minute(self) -> bool:
        """The model answers only after reading the donning's unlabeled first minute."""
        return self.live in ("donning", "film") or self.batch_norm_adapted


NONE = Adaptation("none", "none", "plain", on_band=True, calibratable=True, finetunable=True, classical=True)
ADAPTATIONS: dict[str, Adaptation] = {
    a.name: a
    for a in (
        Adaptation(
            "donning",
            "donning normalisation",
            "donning",
            on_band=False,
            calibratable=True,
            finetunable=True,
            classical=True,
            standardises_donning=True,
        ),
        Adaptation(
            "adabn",
            "AdaBN",
            None,
            on_band=False,
            calibratable=False,
            finetunable=True,
            classical=False,
            batch_norm_adapted=True,
        ),
        Adaptation(
            "film",
            "donning conditioning (FiLM)",
            "film",
            on_band=False,
            calibratable=False,
            finetunable=True,
            classical=False,
            data_parallel=False,
            conditioned=True,
        ),
        Adaptation(
            "coral",
            "feature alignment (CORAL)",
            "plain",
            on_band=True,
            calibratable=True,
            finetunable=True,
            classical=False,
            aligned=True,
        ),
    )
}


def adaptation(name: str | None) -> Adaptation:
    """The kind of this name (None or "none": no adaptation); a clear error listing them otherwise."""
    if name in (None, "", "none"):
        return NONE
    if name not in ADAPTATIONS:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"unknown adaptation {name!r}; choose none, {', '.join(ADAPTATIONS)}"
        )
    return ADAPTATIONS[name]


def adaptation_of(meta: dict[str, Any] | str | None) -> Adaptation:
    """The kind a model's "adaptation" metadata names ({"kind": ..., "seconds": ...}, or the bare name)."""
    name = meta.get("kind", "unnamed") if isinstance(meta, dict) else meta
    if name not in (None, "", "none") and name not in ADAPTATIONS:
        raise TeleFMGError(
            ErrorCode.BAD_FILE,
            f"the model adapts by {name!r}, which this driver does not know; re-export it with `telefmg export`",
        )
    return adaptation(name)
