"""`TrainedModel`: a network with everything needed to run it again - its architecture's config, the
input and output normalisation, how it was calibrated and where it came from - fitted, scored, saved,
loaded and exported in one object (the estimator style of scikit-learn)."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from torch import nn

from telefmg.inference.adaptations import ADAPTATIONS, Adaptation, adaptation
from telefmg.inference.adaptations import adaptation_of as telefmg_adaptation

from .alignment import ALIGN_WEIGHT
from .conditioning import Conditioner, FilmInputs
from .config import ModelConfig, TrainConfig
from .data import Normalizer, Session, data_hash
from .donning import ADAPT_S, adabn, donning_stats, standardise, standardise_sessions
from .registry import build_model, default_config

__all__ = ["TrainedModel"]


def _adaptation(name: str | None) -> dict | None:
    """The metadata of adaptation `name` (telefmg.inference.adaptations), None for none."""
    kind = adaptation(name)
    return None if kind.name not in ADAPTATIONS else {"kind": kind.name, "seconds": ADAPT_S}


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
        kind = telefmg_adaptation(adapt)
        if kind.standardises_donning and norm is None:
            norm = Normalizer.fit(standardise_sessions(sessions, ADAPT_S))
        model = cls(build_model(cfg, seed), cfg, norm or Normalizer.fit(sessions), adaptation=adapt)
        if kind.conditioned:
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
        if self.adapts_by.standardises_donning:
            return standardise_sessions(sessions, self.adaptation_seconds)
        return sessions

    @property
    def adapts_by(self) -> Adaptation:
        """How this model adapts to each donning (telefmg.inference.adaptations; NONE for not at all)."""
        return telefmg_adaptation(self.adaptation)

    @property
    def adaptation_seconds(self) -> float:
        """How much of each donning's start an adapting model reads."""
        return float(self.adaptation["seconds"]) if self.adaptation is not None else ADAPT_S

    @property
    def align_weight(self) -> float:
        """The feature alignment's weight in training: a coral model's, 0 for any other."""
        return ALIGN_WEIGHT if self.adapts_by.aligned else 0.0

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
        if train[0].label_names:  # an imported label set: its names and units go with the model
            self.meta.update(label_names=list(train[0].label_names), label_units=list(train[0].label_units))

    def predict(self, x: np.ndarray, rate_hz: float | None = None) -> np.ndarray:
        """Raw (T, rows, cols) frames of one donning -> (T, outputs) angles in degrees, causal except
        for an adapting model, which reads the donning's first minute (unlabeled) before it answers."""
        from .train import predict

        net, norm, rate = self.net, self.norm, rate_hz or self.rate_hz
        film = self.film()
        if film is not None:
            return norm.y_inverse(predict(net, self.config, film.donning(x, rate)))
        if self.adapts_by.standardises_donning:
            x = standardise(x, donning_stats(x, rate, self.adaptation_seconds))
        elif self.adapts_by.batch_norm_adapted:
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
        """The checkpoint (checkpoint.py): weights, config, normalisation, provenance; no pickled code."""
        from .checkpoint import save_checkpoint

        return save_checkpoint(self, path)

    @classmethod
    def load(cls, path: str | Path) -> TrainedModel:
        """A checkpoint from `save` (weights only: no pickled code is run)."""
        from .checkpoint import load_checkpoint

        return cls(**load_checkpoint(path))

    def export(self, out_dir: str | Path, name: str = "model", notes: dict | None = None) -> dict[str, Path]:
        """NAME.window.onnx and, for the TCN, NAME.step.onnx (the streaming model) into out_dir; notes
        (and the calibration) go into the files' metadata."""
        from .export import export_onnx

        extra = dict(notes or {})
        if "label_names" in self.meta:
            extra.update(joint_names=self.meta["label_names"], joint_units=self.meta["label_units"])
        if self.calibration is not None:
            extra["calibration"] = self.calibration
        if self.adaptation is not None:  # the host standardises each donning's frames before the graph
            extra["adaptation"] = dict(self.adaptation)
            if self.conditioner is not None:  # and conditions them (telefmg.inference.film)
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
