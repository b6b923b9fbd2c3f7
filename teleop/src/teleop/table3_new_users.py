"""Table III's new-user columns for a multi-user model: in one donning the new user follows
`telefmg calibrate`'s prompts, moves through 5 minutes of the paper's protocol, then attempts every
task (the emulator's `prompted_attempts` scenario). Columns, all scored on those attempts:

- `zero-shot`: the multi-user model as it is;
- `calibrated`: after glove-free calibration on the prompts (model_export.calibrate);
- `fine-tuned`: after the paper's recipe (lr 1e-5, 8 epochs, frozen batch norm, the paper's epoch) on
  the 5 protocol minutes, labelled with the virtual user's angles as the `after` columns are;
- `guarded` (when a judge is given): the guarded fine-tuning (model_export.guarded_finetune) on the
  same 5 minutes, a minute of them kept aside: the same donning as the attempts, as a user who
  calibrates after putting the band on.
"""

from __future__ import annotations

import numpy as np

from hil_sim.scenarios import PROMPTED_POOL_MIN, attempts_round_s, make_scenario
from model_export.calibrate import calibrate_model, calibration_session, prompts_end_s
from model_export.data import Session
from model_export.evaluate import WARMUP
from model_export.finetune import RECIPE, finetune
from model_export.trained import TrainedModel
from telefmg.hand.poses import GESTURES, GRASPS

from .taskeval import score_attempts

__all__ = ["new_user_columns"]


def new_user_columns(
    user: str,
    seed: int,
    multi: TrainedModel,
    hand,
    worlds,
    attempts: int,
    emulated,
    rates,
    timing,
    log,
    effort: dict | None = None,
    guard: dict | None = None,
) -> dict:
    """{column: (success rates, angle error)} for one new user; `emulated(user, seed, minutes,
    scenario)` -> (t, x, truth) is Table III's own emulation. effort: {"calibration": settings,
    "recipe": overrides} (tests shorten both). guard: guarded_finetune's keyword arguments (judge,
    min_gain, epochs, lr), for the `guarded` column."""
    effort = effort or {}
    minutes = prompts_end_s() / 60.0 + PROMPTED_POOL_MIN + (8.0 + attempts * attempts_round_s() + 1.0) / 60.0
    t, x, truth = emulated(user, seed, minutes, "prompted_attempts")
    scenario = make_scenario("prompted_attempts", minutes, seed)
    tasks = set(GESTURES) | set(GRASPS)
    segments = [s for s in scenario.segments if s[2] in tasks]
    pool_end = prompts_end_s() + PROMPTED_POOL_MIN * 60.0
    pool_sel = (t > prompts_end_s()) & (t <= pool_end)
    pool = Session(f"{user}/pool", user, x[pool_sel], truth[pool_sel], 40.0)
    prompts = calibration_session(x, t, 0.0, f"{user}/prompts")
    calibrated = calibrate_model(multi, prompts, effort.get("calibration"))
    tuned = finetune(multi, [pool], seed=seed, **{**RECIPE, **effort.get("recipe", {})})
    models = {"zero-shot": multi, "calibrated": calibrated, "fine-tuned": tuned}
    if guard is not None:
        from model_export.guarded_finetune import guarded_finetune

        res = guarded_finetune(multi, [pool], seed=seed, **guard)
        models["guarded"] = res.model
        log(f"table3: {user} guarded in the donning: {res.summary()}")
    out = {}
    after = t > pool_end  # the attempts: scored and errors counted there only
    for tag, m in models.items():
        pred = m.predict(x)
        err = float(np.abs(pred - truth)[after][WARMUP:].mean())
        out[f"{user} {tag}"] = (rates(score_attempts(t, pred, truth, segments, hand, worlds, timing)), err)
        log(f"table3: {user} {tag} (multi-user model): error {err:.2f} deg")
    return out
