"""Issue 17: how much a new user's own donning can cut the error at most, on `make new-users`' data.

For each unseen user (default pop100..pop102) and its one donning (prompts, 13 min of the protocol as
the fine-tuning pool, the last 4 min as the test): the multi-user model zero-shot; a TCN trained from
scratch on the whole pool (last 20 % for early stopping); the multi-user model fine-tuned on the whole
pool (10.4 % of its base data) and on 5 % with ten times the paper's learning rate (1e-4, the paper's
epoch, batch norm frozen). Prints one JSON line per user.

Usage: .venv/bin/python tools/new_user_ceiling.py [WORK] [USERS]   (WORK default build/new-users)
"""

from __future__ import annotations

import json
import sys

from model_export.config import TrainConfig
from model_export.data import Normalizer, Session, load_recordings
from model_export.finetune import finetune, take_fraction
from model_export.new_users import load_trained, mean_error_deg, split_unseen
from model_export.registry import build_model, default_config
from model_export.train import train_model

STRONG = {"lr": 1e-4, "epochs": 8, "paper_epochs": True, "freeze_batchnorm": True}


def main(work: str = "build/new-users", users: str = "pop100,pop101,pop102") -> None:
    model, cfg, norm, base_frames = load_trained(work)
    for user in users.split(","):
        (session,) = load_recordings([f"{work}/data/unseen/{user}.h5"])
        _, pool, test, _ = split_unseen(session, 4.0)
        zero_shot = mean_error_deg(model, cfg, [test], norm)
        k = int(0.8 * len(pool))
        fit = Session("fit", user, pool.x[:k], pool.y[:k], pool.rate_hz)
        val = Session("val", user, pool.x[k:], pool.y[k:], pool.rate_hz)
        own_norm, own_cfg = Normalizer.fit([fit]), default_config("tcn")
        own = build_model(own_cfg, 0)
        train_model(own, own_cfg, TrainConfig(epochs=10, max_steps_per_epoch=300), [fit], [val], own_norm, False)
        errors = {
            "zero_shot": zero_shot,
            "scratch_on_donning": mean_error_deg(own, own_cfg, [test], own_norm),
            "finetune_pool_lr1e-4": mean_error_deg(finetune(model, cfg, [pool], norm, **STRONG), cfg, [test], norm),
            "finetune5_lr1e-4": mean_error_deg(
                finetune(model, cfg, take_fraction([pool], int(0.05 * base_frames)), norm, **STRONG),
                cfg,
                [test],
                norm,
            ),
        }
        cuts = {k: 100 * (1 - v / zero_shot) for k, v in errors.items() if k != "zero_shot"}
        print(json.dumps({"user": user, "pool_frames": len(pool), **errors, "cut_percent": cuts}), flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
