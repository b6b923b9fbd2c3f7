"""Why the paper's fine-tuning recipe (lr 1e-5, 8 epochs) barely moved the model here, measured: the
same base checkpoint and new-user data fine-tuned under each candidate cause in turn, side by side.

Variants (each at 1, 2, 5, 10 % of the base data, scored on the new user's held-out session):
- `trainer epochs`: the trainer's own epoch (every frame once as a target in batches of ~3,600),
- `paper epochs`: every window once per epoch, 32 windows a step (the paper's count of steps),
- `paper epochs + frozen BN`: the same with the batch-norm layers kept at the base statistics,
- `paper epochs + frozen BN + user input norm`: and the input normalisation re-fitted to the new
  user's fine-tuning frames (needs no labels),
- `trainer epochs at lr 1e-4`: what Table III used instead.

Run: python -m research.finetune_study --model tcn.pt --base-training-frames N --data u1.h5 ... --out DIR
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from model_export.data import Normalizer, Session, load_recordings, split_sessions
from model_export.finetune import finetune, take_fraction
from model_export.trained import TrainedModel

__all__ = ["VARIANTS", "run_study", "user_input_norm"]

VARIANTS = {
    "trainer epochs": {"paper_epochs": False, "freeze_batchnorm": False, "user_norm": False, "lr": 1e-5},
    "paper epochs": {"paper_epochs": True, "freeze_batchnorm": False, "user_norm": False, "lr": 1e-5},
    "paper epochs + frozen BN": {"paper_epochs": True, "freeze_batchnorm": True, "user_norm": False, "lr": 1e-5},
    "paper epochs + frozen BN + user input norm": {
        "paper_epochs": True,
        "freeze_batchnorm": True,
        "user_norm": True,
        "lr": 1e-5,
    },
    "trainer epochs at lr 1e-4": {"paper_epochs": False, "freeze_batchnorm": False, "user_norm": False, "lr": 1e-4},
}


def user_input_norm(norm: Normalizer, sessions: list[Session]) -> Normalizer:
    """The base normaliser with its input statistics taken from the new user's frames (labels kept)."""
    fitted = Normalizer.fit(sessions)
    return dataclasses.replace(norm, x_mean=fitted.x_mean, x_std=fitted.x_std)


def run_study(model: TrainedModel, base_frames: int, users: dict, fractions, variants=VARIANTS, log=print) -> dict:
    """users: name -> (fine-tuning pool, test sessions). Returns variant -> user -> rows."""
    out: dict = {}
    for vname, v in variants.items():
        out[vname] = {}
        for user, (pool, test) in users.items():
            before = float(model.errors(test).mean())
            rows = [{"fraction": 0.0, "error_deg": before}]
            for f in fractions:
                t0 = time.perf_counter()
                data = take_fraction(pool, int(round(f * base_frames)))
                base = dataclasses.replace(model, norm=user_input_norm(model.norm, data)) if v["user_norm"] else model
                m = finetune(
                    base,
                    data,
                    epochs=8,
                    lr=v["lr"],
                    paper_epochs=v["paper_epochs"],
                    freeze_batchnorm=v["freeze_batchnorm"],
                )
                err = float(m.errors(test).mean())
                rows.append({"fraction": f, "error_deg": err, "seconds": time.perf_counter() - t0})
                log(f"{vname} | {user} | {f:.0%}: {before:.2f} -> {err:.2f} deg ({time.perf_counter() - t0:.0f} s)")
            out[vname][user] = rows
    return out


def markdown(study: dict, fractions) -> str:
    head = "| variant | " + " | ".join(f"{f:.0%} cut" for f in fractions) + " |"
    lines = [head, "|---|" + "---|" * len(fractions)]
    for vname, users in study.items():
        cuts = []
        for k in range(1, len(fractions) + 1):
            c = [100 * (1 - rows[k]["error_deg"] / rows[0]["error_deg"]) for rows in users.values()]
            cuts.append(f"{np.mean(c):.0f} % ({min(c):.0f}..{max(c):.0f})")
        lines.append(f"| {vname} | " + " | ".join(cuts) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", required=True, help="the base model (.pt)")
    p.add_argument("--base-training-frames", type=int, required=True, help="frames the base model was trained on")
    p.add_argument("--data", nargs="+", required=True, help="one HDF5 per new user; its last session is the test")
    p.add_argument("--fractions", default="0.01,0.02,0.05,0.1")
    p.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated names from the docstring")
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    model = TrainedModel.load(a.model)
    users = {}
    for path in a.data:
        sessions = load_recordings([path], label="angles")
        users[sessions[0].user or Path(path).stem] = split_sessions(sessions, 1)
    fractions = tuple(float(f) for f in a.fractions.split(","))
    chosen = {k: VARIANTS[k] for k in a.variants.split(",")}
    study = run_study(
        model,
        a.base_training_frames,
        users,
        fractions,
        chosen,
        log=lambda s: print(s, file=sys.stderr, flush=True),
    )
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "finetune_study.json").write_text(json.dumps({"fractions": fractions, "study": study}, indent=1))
    (out / "finetune_study.md").write_text(markdown(study, fractions))
    print(markdown(study, fractions))
    return 0


if __name__ == "__main__":
    sys.exit(main())
