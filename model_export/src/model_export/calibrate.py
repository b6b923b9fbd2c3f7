"""Glove-free calibration for a new user: the frames of about a minute of prompted poses
(`telefmg.hand.poses.PROMPTS`), labelled with the poses the person was asked to make, adapt a trained model.

The label of a frame is the prompted trajectory: the rest pose during the rest, each prompt's pose while
it is held, and a minimum-jerk move between them (the PROMPT_MOVE_S the person was given).

What is adapted: one gain and one offset per sensor on the model's normalised input, the network
itself frozen (batch norm at its base statistics). A new donning or a new forearm changes how hard
each FSR is pressed (contact, fat layer, part spread; hil_sim/fsr.py and forearm.py), which is a
per-sensor gain and offset; 56 numbers cannot over-fit a minute of held poses the way the network's
weights do (fine-tuning every weight on the prompts doubled a new user's error, docs/RESULTS.md).
The fitted gains and offsets fold into the input normalisation, so the exported graph is unchanged.
"""

from __future__ import annotations

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.hand.minjerk import min_jerk_path
from telefmg.hand.poses import PROMPT_HOLD_S, PROMPT_MOVE_S, PROMPT_REST_S, PROMPTS, REST_POSE

from .data import Session
from .trained import TrainedModel

__all__ = ["prompted_labels", "calibration_session", "calibrate_model", "CALIBRATION", "prompts_end_s"]

# how the model is adapted (recorded in the calibrated model's metadata); the pull toward no change
# was chosen on development users never scored elsewhere (research/calibration_dev.py, docs/RESULTS.md)
# The fit stops early once `patience` steps gained less than `tolerance` of the loss: each step runs
# the model over every frame, and the stop lands within 0.003 deg of all 300 steps on three emulated
# users, 2.3x sooner.
CALIBRATION = {
    "adapts": "per-sensor input gain and offset",
    "steps": 300,
    "lr": 0.02,
    "pull": 0.5,
    "patience": 25,
    "tolerance": 1e-4,
}
GAIN_RANGE = (0.5, 2.0)


def prompts_end_s() -> float:
    return PROMPT_REST_S + len(PROMPTS) * (PROMPT_MOVE_S + PROMPT_HOLD_S)


def prompted_labels(t: np.ndarray) -> np.ndarray:
    """(T,) seconds from the start of the rest -> (T, 10) prompted angles, deg."""
    t = np.asarray(t, dtype=float)
    keys_t, keys_a = [0.0, PROMPT_REST_S], [REST_POSE, REST_POSE]
    for angles in PROMPTS.values():
        keys_t += [keys_t[-1] + PROMPT_MOVE_S, keys_t[-1] + PROMPT_MOVE_S + PROMPT_HOLD_S]
        keys_a += [angles, angles]
    return min_jerk_path(np.array(keys_t), np.array(keys_a), t).astype(np.float32)


def calibration_session(
    x: np.ndarray, t_s: np.ndarray, rest_start_s: float, name: str = "calibration", rate_hz: float = 40.0
) -> Session:
    """The prompted frames (device times t_s, the rest began at rest_start_s) with their labels."""
    rel = np.asarray(t_s, dtype=float) - rest_start_s
    keep = (rel >= 0) & (rel <= prompts_end_s())
    x_kept = np.asarray(x)[keep].astype(np.float32)
    return Session(name, "", x_kept, prompted_labels(rel[keep]), rate_hz, np.asarray(t_s)[keep])


def calibrate_model(trained: TrainedModel, session: Session, settings: dict | None = None) -> TrainedModel:
    """The model with the per-sensor input gain and offset that fit the prompted session best,
    L2-pulled toward no change, folded into a copy of its normaliser (the network is shared)."""
    import dataclasses

    import torch

    from .registry import MODE

    model, cfg, norm = trained.net, trained.config, trained.norm
    if not trained.adapts_by.calibratable:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"a model that adapts by {trained.adapts_by.name} cannot be calibrated; calibrate a model "
            "trained with --adapt donning, coral or none",
        )
    (session,) = trained.seen([session])  # a donning model reads the prompts' minute standardised
    st = {**CALIBRATION, **(settings or {})}
    model.eval()
    for p in model.parameters():
        p.requires_grad_(False)
    x = torch.from_numpy(norm.x(session.x))
    y = torch.from_numpy(norm.y(session.y))
    sensors = x.shape[1] * x.shape[2]
    log_gain = torch.zeros(sensors, requires_grad=True)
    offset = torch.zeros(sensors, requires_grad=True)
    opt = torch.optim.Adam([log_gain, offset], lr=st["lr"])
    warm = cfg.receptive_field - 1 if MODE[cfg.kind] == "sequence" else 0
    lo, hi = np.log(GAIN_RANGE[0]), np.log(GAIN_RANGE[1])
    losses: list[float] = []
    for _ in range(int(st["steps"])):
        g = log_gain.clamp(lo, hi).exp().reshape(x.shape[1:])
        xa = x * g + offset.reshape(x.shape[1:])
        pred = _forward(model, cfg, xa)
        loss = torch.mean((pred[warm:] - y[warm:]) ** 2) + st["pull"] * (log_gain.pow(2).mean() + offset.pow(2).mean())
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
        if _settled(losses, int(st["patience"]), float(st["tolerance"])):
            break
    for p in model.parameters():
        p.requires_grad_(True)
    g = np.exp(np.clip(log_gain.detach().numpy(), lo, hi))
    o = offset.detach().numpy()
    # (x - m) / s * g + o  ==  (x - (m - o * s / g)) / (s / g)
    x_std = (norm.x_std / g).astype(np.float32)
    x_mean = (norm.x_mean - o * norm.x_std / g).astype(np.float32)
    return dataclasses.replace(trained, norm=dataclasses.replace(norm, x_mean=x_mean, x_std=x_std))


def _settled(losses: list[float], patience: int, tolerance: float) -> bool:
    """The last `patience` steps lowered the best loss by less than `tolerance` of it."""
    if patience <= 0 or len(losses) <= patience:
        return False
    before = min(losses[:-patience])
    return before - min(losses[-patience:]) < tolerance * before


def _forward(model, cfg, x):
    """Normalised (T, rows, cols) -> (T, outputs), frame t from frames <= t, with gradients."""
    from .registry import MODE
    from .train import frame_windows

    if MODE[cfg.kind] == "sequence":
        return model(x[None])[0]
    return model(frame_windows(x, cfg.window))[:, -1]
