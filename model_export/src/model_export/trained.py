"""`TrainedModel`: a network with everything needed to run it again - its architecture's config, the
input and output normalisation, how it was calibrated and where it came from - fitted, scored, saved,
loaded and exported in one object (the estimator style of scikit-learn)."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from torch import nn

from telefmg.errors import ErrorCode, TeleFMGError

from .alignment import ALIGN_WEIGHT
from .conditioning import Conditioner, FilmInputs
from .config import ModelConfig, TrainConfig
from .data import Normalizer, Session, data_hash
from .donning import ADAPT_S, adabn, donning_stats, standardise, standardise_sessions
from .registry import build_model, default_config

__all__ = ["TrainedModel", "FORMAT", "ADAPTATIONS"]

FORMAT = "telefmg-model"
ADAPTATIONS = ("donning", "adabn", "film", "coral")


def _adaptation(kind: str | None) -> dict | None:
    if kind in (None, "none"):
        return None
    if kind not in ADAPTATIONS:
        choose = ", ".join(ADAPTATIONS)
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"unknown adaptation {kind!r}; choose none, {choose}")
    return {"kind": kind, "seconds": ADAPT_S}


@dataclass
class TrainedModel:
    net: nn.Module
    config: ModelConfig
    norm: Normalizer
    # provenance: rate_hz, data_hash, train_frames, sessions, history (what `train` saw and did)
    meta: dict = field(default_factory=dict)
    calibration: dict | None = None  # how it was adapted to a person after training (`telefmg calibrate`)
    # how it adapts to each new donning from its unlabeled first minute (donning.py): None, or
    # {"kind": "donning" | "adabn" | "film" | "coral", "seconds": 60}
    adaptation: dict | None = None
    # film: maps a summary of the donning's first minute to a gain and offset per cell (conditioning.py)
    conditioner: Conditioner | None = None

    @classmethod
    def new(
        cls,
        arch: str,
        sessions: list[Session],
        seed: int | None = 0,
        norm: Normalizer | None = None,
        adaptation: str | None = None,
    ) -> TrainedModel:
        """An untrained `arch` sized for these sessions' grid and labels, normalised on them;
        adaptation "donning" trains it on per-donning standardised frames (donning.py), "film" also on a
        summary of each donning's first minute (conditioning.py), "coral" with its features aligned
        between donnings (alignment.py)."""
        rows, cols = sessions[0].x.shape[1:]
        cfg = default_config(arch, rows, cols, sessions[0].y.shape[1])
        adapt = _adaptation(adaptation)
        kind = adapt["kind"] if adapt is not None else None
        if kind == "donning" and norm is None:
            norm = Normalizer.fit(standardise_sessions(sessions, ADAPT_S))
        model = cls(build_model(cfg, seed), cfg, norm or Normalizer.fit(sessions), adaptation=adapt)
        if kind == "film":
            model.conditioner = Conditioner(rows, cols)
            FilmInputs(model.conditioner, model.norm, ADAPT_S).fit(sessions)
        return model

    @classmethod
    def fit(
        cls,
        arch: str,
        train: list[Session],
        val: list[Session],
        tcfg: TrainConfig,
        norm: Normalizer | None = None,
        progress: bool = False,
        adaptation: str | None = None,
    ) -> TrainedModel:
        """Train `arch` on `train`, early-stopping on `val` (never the test sessions)."""
        model = cls.new(arch, train, tcfg.seed, norm, adaptation)
        model.train(tcfg, train, val, progress=progress)
        return model

    def train(self, tcfg: TrainConfig, train: list[Session], val: list[Session], progress: bool = False) -> dict:
        """Train (or go on training) in place; the provenance records the data and the history."""
        from .train import train_model

        seen, seen_val = self.seen(train), self.seen(val)
        film, align = self.film(), self.align_weight  # conditioning, feature alignment
        result = train_model(
            self.net, self.config, tcfg, seen, seen_val, self.norm, progress, film=film, align_weight=align
        )
        self.record_training(train, result["history"])
        return result

    def seen(self, sessions: list[Session]) -> list[Session]:
        """The sessions as the network is trained on them: each donning standardised by its own first
        minute for a donning model, as they are otherwise (fine-tuning and calibration use this too)."""
        if self.adaptation_kind == "donning":
            return standardise_sessions(sessions, self.adaptation_seconds)
        return sessions

    @property
    def adaptation_kind(self) -> str | None:
        return self.adaptation["kind"] if self.adaptation is not None else None

    @property
    def adaptation_seconds(self) -> float:
        """How much of each donning's start an adapting model reads."""
        return float(self.adaptation["seconds"]) if self.adaptation is not None else ADAPT_S

    @property
    def align_weight(self) -> float:
        """The feature alignment's weight in training: a coral model's, 0 for any other."""
        return ALIGN_WEIGHT if self.adaptation_kind == "coral" else 0.0

    def film(self) -> FilmInputs | None:
        """How a conditioned model's inputs are made (None for any other model)."""
        if self.conditioner is None or self.adaptation is None:
            return None
        return FilmInputs(self.conditioner, self.norm, self.adaptation_seconds)

    def record_training(self, train: list[Session], history: list[dict]) -> None:
        """The provenance of a training on `train` (also for one run elsewhere, e.g. data-parallel)."""
        self.meta.update(
            rate_hz=float(train[0].rate_hz),
            data_hash=data_hash(train),
            train_frames=sum(len(s) for s in train),
            sessions=[s.name for s in train],
            history=history,
        )

    def predict(self, x: np.ndarray, rate_hz: float | None = None) -> np.ndarray:
        """Raw (T, rows, cols) frames of one donning -> (T, outputs) angles in degrees, causal except
        for an adapting model, which reads the donning's first minute (unlabeled) before it answers."""
        from .train import predict

        net, norm, rate = self.net, self.norm, rate_hz or self.rate_hz
        film = self.film()
        if film is not None:
            return norm.y_inverse(predict(net, self.config, film.donning(x, rate)))
        if self.adaptation_kind == "donning":
            x = standardise(x, donning_stats(x, rate, self.adaptation_seconds))
        elif self.adaptation_kind == "adabn":
            net, norm = adabn(net, self.config, norm, x, rate, self.adaptation_seconds)
        return norm.y_inverse(predict(net, self.config, norm.x(x)))

    def errors(self, sessions: list[Session]) -> np.ndarray:
        """Absolute errors (frames, outputs) in degrees over these sessions, past each one's warm-up."""
        from .evaluate import prediction_errors

        return prediction_errors([self.predict(s.x, s.rate_hz) for s in sessions], sessions)

    def copy(self) -> TrainedModel:
        return copy.deepcopy(self)

    @property
    def rate_hz(self) -> float:
        return float(self.meta.get("rate_hz", 40.0))

    def save(self, path: str | Path) -> Path:
        meta = dict(self.meta)
        if self.calibration is not None:
            meta["calibration"] = self.calibration
        if self.adaptation is not None:
            meta["adaptation"] = self.adaptation
        torch.save(
            {
                "format": FORMAT,
                "version": 1,
                "config": self.config.as_dict(),
                "state_dict": self.net.state_dict(),
                "norm": {k: torch.as_tensor(v) for k, v in self.norm.as_dict().items()},
                **({"conditioner": self.conditioner.state_dict()} if self.conditioner is not None else {}),
                "meta": meta,
            },
            path,
        )
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> TrainedModel:
        """A checkpoint from `save` (weights only: no pickled code is run)."""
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
        conditioner = (
            Conditioner.restored(cfg.grid_rows, cfg.grid_cols, ck["conditioner"]) if "conditioner" in ck else None
        )
        return cls(net, cfg, norm, meta, calibration, adaptation, conditioner)

    def export(self, out_dir: str | Path, name: str = "model", notes: dict | None = None) -> dict[str, Path]:
        """NAME.window.onnx and, for the TCN, NAME.step.onnx (the streaming model) into out_dir; notes
        (and the calibration) go into the files' metadata."""
        from .export import export_onnx

        extra = dict(notes or {})
        if self.calibration is not None:
            extra["calibration"] = self.calibration
        if self.adaptation is not None:  # the host standardises each donning's frames before the graph
            extra["adaptation"] = dict(self.adaptation)
            if self.conditioner is not None:  # and conditions them (telefmg.donning_film)
                extra["adaptation"].update(self.conditioner.as_metadata())
        return export_onnx(
            self.net,
            self.config,
            self.norm.as_dict(),
            out_dir,
            self.rate_hz,
            str(self.meta.get("data_hash", "")),
            name,
            extra=extra or None,
        )
