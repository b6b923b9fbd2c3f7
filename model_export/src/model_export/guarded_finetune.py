"""Fine-tuning that never leaves a new user worse: a validation minute of the user's own data is kept
aside, the fine-tuning stops at the epoch that minute likes best, and the result is refused (the base
model returned unchanged) unless that minute's error went down. `telefmg finetune --model-out`,
Table III's `guarded` column and the studies use it; the paper's recipe is `finetune.finetune`."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from telefmg.errors import ErrorCode, TeleFMGError

from .data import Session
from .finetune import finetune
from .trained import TrainedModel

__all__ = ["GuardedResult", "hold_out", "guarded_finetune", "VALIDATION_S", "MIN_GAIN_DEG"]

VALIDATION_S = 60.0  # the minute kept aside
MIN_GAIN_DEG = 0.05  # a gain smaller than this on the minute is noise: the base model is kept


@dataclass
class GuardedResult:
    model: TrainedModel
    kept: bool  # True: the fine-tuned model; False: the base model, refused
    before: float  # the base model's error on the validation minute (the judge's unit)
    after: float  # the fine-tuned model's (before the choice)
    validation_frames: int

    def summary(self) -> dict:
        return {
            "kept": self.kept,
            "validation_before": round(self.before, 2),
            "validation_after": round(self.after, 2),
            "validation_frames": self.validation_frames,
        }


def _angle_error(model: TrainedModel, sessions: list[Session]) -> float:
    return float(model.errors(sessions).mean())


def hold_out(sessions: list[Session], seconds: float, min_frames: int) -> tuple[list[Session], list[Session]]:
    """(train, validation): the last `seconds` of the data, taken from the end of each session in
    proportion to its length (so the minute holds every kind of recording), each piece at least
    min_frames long; the rest trains."""
    total = sum(len(s) for s in sessions)
    rate = sessions[0].rate_hz if sessions else 40.0
    want = int(round(seconds * rate))
    if total - want < 2 * min_frames or want < min_frames:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"the new user's data is {total / rate:.0f} s: too short to keep {seconds:g} s aside for validation "
            f"and still train (record at least {(want + 2 * min_frames) / rate:.0f} s)",
        )
    train, val = [], []
    for s in sessions:
        k = max(min_frames, int(round(want * len(s) / total)))
        if len(s) - k < min_frames:  # too short to split: all of it trains
            train.append(s)
            continue
        cut = len(s) - k
        train.append(Session(s.name, s.user, s.x[:cut], s.y[:cut], s.rate_hz))
        val.append(Session(f"{s.name}/validation", s.user, s.x[cut:], s.y[cut:], s.rate_hz))
    if not val:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"no session of the new user's data is long enough to keep part of it aside ({min_frames} frames "
            "and more on each side): record longer sessions",
        )
    return train, val


def guarded_finetune(
    trained: TrainedModel,
    sessions: list[Session],
    validation_s: float = VALIDATION_S,
    epochs: int = 8,
    lr: float = 1e-4,
    seed: int = 0,
    patience: int = 2,
    judge: Callable[[TrainedModel, list[Session]], float] | None = None,
    min_gain: float = MIN_GAIN_DEG,
    **recipe,
) -> GuardedResult:
    """finetune() on all but the validation minute, early-stopped on it, kept only if it got better.
    judge(model, validation) -> lower is better (default: the mean angle error, deg); the result is
    kept only if it beats the base model's by more than min_gain in the judge's unit. Table III's
    judge is the share of frames whose robot pose misses the user's (teleop.taskeval)."""
    rf = trained.config.receptive_field
    train, val = hold_out(sessions, validation_s, rf + 40)
    judge = judge or _angle_error
    before = float(judge(trained, val))
    tuned = finetune(trained, train, epochs=epochs, lr=lr, seed=seed, validation=val, patience=patience, **recipe)
    after = float(judge(tuned, val))
    kept = after < before - min_gain
    return GuardedResult(tuned if kept else trained.copy(), kept, before, after, sum(len(s) for s in val))
