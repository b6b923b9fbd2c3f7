"""How much a new user's own donning can cut the error at most, on `make new-users`' data.

For each unseen user (default pop100..pop102) and its one donning (prompts, 13 min of the protocol as
the fine-tuning pool, the last 4 min as the test): the multi-user model zero-shot; a TCN trained from
scratch on the whole pool (last 20 % for early stopping); the multi-user model fine-tuned on the whole
pool (10.4 % of its base data) and on 5 % with ten times the paper's learning rate (1e-4, the paper's
epoch, batch norm frozen). Prints one JSON line per user.

Usage: .venv/bin/python -m research.new_user_ceiling [WORK] [USERS]   (WORK default build/new-users)
"""

from __future__ import annotations

import json
import sys
from typing import Any

from model_export.config import TrainConfig
from model_export.data import Session, load_recordings
from model_export.finetune import finetune, take_fraction
from model_export.trained import TrainedModel

from .new_users import load_trained, mean_error_deg, split_unseen

STRONG: dict[str, Any] = {"lr": 1e-4, "epochs": 8, "paper_epochs": True, "freeze_batchnorm": True}


def main(work: str = "build/new-users", users: str = "pop100,pop101,pop102") -> None:
    model = load_trained(work)
    base_frames = int(model.meta["train_frames"])
    for user in users.split(","):
        (session,) = load_recordings([f"{work}/data/unseen/{user}.h5"])
        _, pool, test, _ = split_unseen(session, 4.0)
        zero_shot = mean_error_deg(model, [test])
        k = int(0.8 * len(pool))
        fit = Session("fit", user, pool.x[:k], pool.y[:k], pool.rate_hz)
        val = Session("val", user, pool.x[k:], pool.y[k:], pool.rate_hz)
        own = TrainedModel.fit("tcn", [fit], [val], TrainConfig(epochs=10, max_steps_per_epoch=300))
        errors = {
            "zero_shot": zero_shot,
            "scratch_on_donning": mean_error_deg(own, [test]),
            "finetune_pool_lr1e-4": mean_error_deg(finetune(model, [pool], **STRONG), [test]),
            "finetune5_lr1e-4": mean_error_deg(
                finetune(model, take_fraction([pool], int(0.05 * base_frames)), **STRONG), [test]
            ),
        }
        cuts = {k: 100 * (1 - v / zero_shot) for k, v in errors.items() if k != "zero_shot"}
        print(json.dumps({"user": user, "pool_frames": len(pool), **errors, "cut_percent": cuts}), flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
