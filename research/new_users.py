"""`python -m research.new_users` (`make new-users`): a new user in a minute, measured on the
emulator's population, side by side in one run:

- zero-shot: one TCN trained on many virtual users (pop0..), scored on users it never saw
  (pop100..) against its error on new donnings of users it trained on; beside it, a single-user TCN
  trained on as many frames of one user (`train`);
- glove-free calibration: each unseen user's session starts with `telefmg calibrate`'s prompts (the
  emulator's `prompted_protocol` scenario); the model is adapted on them (model_export.calibrate);
- glove fine-tuning, the paper's recipe: lr 1e-5, 8 epochs, 1-10 % of the base training frames from
  the same donning after the prompts, in runs spread over it so that a share holds every phase of
  the protocol as a shorter recording of it would; beside it at 5 %, the pool's first frames in order.

Every method is scored on the same frames: the last TEST_MIN minutes of each unseen user's session
(glove labels, as in the paper). The emulator runs through its command, never imported.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from model_export.calibrate import CALIBRATION, calibrate_model, calibration_session, prompts_end_s
from model_export.config import TrainConfig
from model_export.data import Session, load_recordings
from model_export.finetune import RECIPE, finetune, take_fraction
from model_export.trained import TrainedModel

from .sim_command import sim_dataset

__all__ = ["FIGURES", "Plan", "load_trained", "mean_error_deg", "run_new_users", "split_unseen"]

# what `make new-users` writes into bench/results.json
FIGURES = (
    "zero_shot_ratio",
    "calib60_cut_percent",
    "calib60_cut_percent_soon",
    "finetune5_cut_percent",
    "finetune5_in_order_cut_percent",
)


@dataclass(frozen=True)
class Plan:
    train_users: int = 16  # pop0 .. pop15
    train_sessions: int = 2  # per user (one more is held out: a new donning)
    session_min: float = 4.0
    unseen_first: int = 100  # pop100 ..
    unseen: int = 10
    unseen_min: float = 18.0  # prompts, then the protocol: fine-tuning pool, then the test
    test_min: float = 4.0
    soon_min: float = 12.0  # calibration is also scored on the minutes right after it (the pool's frames)
    fractions: tuple = (0.01, 0.02, 0.05, 0.1)
    curve_users: int = 3  # the 1-10 % curve on the first few unseen users; 5 % on all
    share_pieces: int = 8  # a share: runs spread over the pool (every protocol phase), finetune.take_fraction
    epochs: int = 10
    max_steps: int = 300
    seed: int = 0
    jobs: int = 2


def _sim(out: Path, user: str, sessions: int, minutes: float, seed: int, scenario: str, jobs: int) -> Path:
    path = out / f"{user}.h5"
    if path.exists():
        return path
    sim_dataset(
        *("--out", str(out), "--user", user, "--sessions", str(sessions), "--minutes", repr(minutes)),
        *("--seed", str(seed), "--scenario", scenario, "--jobs", str(jobs)),
    )
    return path


def load_trained(work: str | Path, name: str = "multi_user") -> TrainedModel:
    """A model this run trained (`multi_user` or `single_user`); meta["train_frames"] its data's size."""
    return TrainedModel.load(Path(work) / f"{name}.pt")


def _train(name: str, train: list[Session], val: list[Session], plan: Plan, work: Path, log) -> TrainedModel:
    path = work / f"{name}.pt"
    if path.exists():
        return load_trained(work, name)
    t0 = time.perf_counter()
    tcfg = TrainConfig(epochs=plan.epochs, max_steps_per_epoch=plan.max_steps, seed=plan.seed)
    model = TrainedModel.fit("tcn", train, val, tcfg)
    model.save(path)
    log(f"new-users: trained {name} on {model.meta['train_frames']} frames in {time.perf_counter() - t0:.0f} s")
    return model


def split_unseen(s: Session, test_min: float, soon_min: float = 0.0) -> tuple[Session, Session, Session, Session]:
    """(prompted calibration, glove fine-tuning pool, test, the pool's first soon_min minutes) of one
    prompted_protocol session."""
    assert s.t_s is not None
    rate = s.rate_hz
    calib = calibration_session(s.x, s.t_s, 0.0, f"{s.name}/calibration", rate)
    after = s.t_s > prompts_end_s()
    test_n = int(test_min * 60 * rate)
    idx = np.flatnonzero(after)
    pool_idx, test_idx = idx[:-test_n], idx[-test_n:]
    pool = Session(f"{s.name}/pool", s.user, s.x[pool_idx], s.y[pool_idx], rate)
    test = Session(f"{s.name}/test", s.user, s.x[test_idx], s.y[test_idx], rate)
    soon_idx = pool_idx[: int(soon_min * 60 * rate)]
    soon = Session(f"{s.name}/soon", s.user, s.x[soon_idx], s.y[soon_idx], rate)
    return calib, pool, test, soon


def mean_error_deg(model: TrainedModel, sessions: list[Session]) -> float:
    return float(model.errors(sessions).mean())


def run_new_users(work: str | Path, plan: Plan = Plan(), log=print) -> dict:
    work = Path(work)
    t_start = time.perf_counter()
    data = work / "data"
    pop = [f"pop{k}" for k in range(plan.train_users)]
    unseen = [f"pop{plan.unseen_first + k}" for k in range(plan.unseen)]
    n_single = plan.train_users * plan.train_sessions + 4
    paths = {
        u: _sim(data / "multi", u, plan.train_sessions + 1, plan.session_min, plan.seed, "protocol", plan.jobs)
        for u in pop
    }
    single_path = _sim(data / "single", "train", n_single, plan.session_min, plan.seed, "protocol", plan.jobs)
    unseen_paths = {
        u: _sim(data / "unseen", u, 1, plan.unseen_min, plan.seed + 500, "prompted_protocol", plan.jobs) for u in unseen
    }
    log(f"new-users: data ready ({time.perf_counter() - t_start:.0f} s)")
    multi_train: list[Session] = []
    multi_val: list[Session] = []
    trained_test: list[Session] = []
    n_val = max(1, min(4, plan.train_users // 4))  # users whose held-out donning is validation
    for k, u in enumerate(pop):
        s = load_recordings([paths[u]])
        multi_train += s[: plan.train_sessions]
        (multi_val if k >= plan.train_users - n_val else trained_test).append(s[plan.train_sessions])
    single = load_recordings([single_path])
    multi = _train("multi_user", multi_train, multi_val, plan, work, log)
    one = _train("single_user", single[:-4], single[-4:], plan, work, log)
    base_frames, rf = int(multi.meta["train_frames"]), multi.config.receptive_field
    rows: dict = {}
    for j, u in enumerate(unseen):
        (sess,) = load_recordings([unseen_paths[u]])
        calib, pool, test, soon = split_unseen(sess, plan.test_min, plan.soon_min)
        row = {"single_user": mean_error_deg(one, [test]), "zero_shot": mean_error_deg(multi, [test])}
        calibrated = calibrate_model(multi, calib)
        row["calibrated"] = mean_error_deg(calibrated, [test])
        row["zero_shot_soon"] = mean_error_deg(multi, [soon])
        row["calibrated_soon"] = mean_error_deg(calibrated, [soon])
        fractions = plan.fractions if j < plan.curve_users else (0.05,)
        for f in fractions:
            n = int(round(f * base_frames))
            if n > len(pool):
                continue  # the donning holds too little for this share
            runs = max(1, min(plan.share_pieces, n // (2 * rf)))  # runs of 2 receptive fields or more
            tuned = finetune(multi, take_fraction([pool], n, runs), seed=plan.seed, **RECIPE)
            row[f"finetune_{f:g}"] = mean_error_deg(tuned, [test])
            if f == 0.05:  # beside it, the share as the pool's first minutes (the protocol's easier phases)
                tuned = finetune(multi, take_fraction([pool], n), seed=plan.seed, **RECIPE)
                row["finetune_0.05_in_order"] = mean_error_deg(tuned, [test])
        rows[u] = row
        log(f"new-users: {u}: " + ", ".join(f"{k} {v:.2f}" for k, v in row.items()))
    trained_err = mean_error_deg(multi, trained_test)
    single_own = mean_error_deg(one, single[-4:])

    def mean(key):
        return float(np.mean([r[key] for r in rows.values() if key in r]))

    def cut(key, against="zero_shot"):
        return float(np.mean([100 * (1 - r[key] / r[against]) for r in rows.values() if key in r]))

    result = {
        "plan": asdict(plan),
        "recipe": RECIPE,
        "calibration": CALIBRATION,
        "base_frames": base_frames,
        "multi_user_on_trained_users_deg": trained_err,
        "single_user_on_own_new_donnings_deg": single_own,
        "per_user": rows,
        "mean": {k: mean(k) for k in rows[unseen[0]]},
        "zero_shot_ratio": mean("zero_shot") / trained_err,
        "calib60_cut_percent": cut("calibrated"),
        "calib60_cut_percent_soon": cut("calibrated_soon", "zero_shot_soon"),
        "finetune5_cut_percent": cut("finetune_0.05"),
        "finetune5_in_order_cut_percent": cut("finetune_0.05_in_order"),
        "finetune_curve_cut_percent": {f"{f:g}": cut(f"finetune_{f:g}") for f in plan.fractions},
        "seconds": time.perf_counter() - t_start,
    }
    (work / "new_users.json").write_text(json.dumps(result, indent=1))
    return result


def _args(p) -> None:
    from telefmg.cli.args import whole

    p.add_argument("--out", default="build/new-users", help="the folder for its data, models and new_users.json")
    p.add_argument("--unseen", type=whole(1, 1000, "a user count"), default=10, help="unseen users")
    p.add_argument("--results", default="bench/results.json", help="the figures are merged into this JSON")


def _main(args) -> int:
    res = run_new_users(args.out, Plan(unseen=args.unseen), log=lambda s: print(s, file=sys.stderr, flush=True))
    path = Path(args.results)
    figures = json.loads(path.read_text()) if path.exists() else {}
    for k in FIGURES:
        figures[k] = round(res[k], 3)
        print(f"{k}: {res[k]:.3f}")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(figures, indent=1) + "\n")
    return 0


DESCRIPTION = (
    "Generates the emulator's population data, trains a multi-user and a single-user TCN, and scores both, "
    "calibration and fine-tuning on users never seen (docs/RESULTS.md). Writes zero_shot_ratio, "
    "calib60_cut_percent (on the test frames every method shares, the donning's last minutes), "
    "calib60_cut_percent_soon (the 12 minutes right after the calibration), finetune5_cut_percent (5 % of the "
    "base data, spread over the donning) and finetune5_in_order_cut_percent (its first minutes) into "
    "bench/results.json. Reuses what WORK already holds; about 30 minutes on 2 cores from nothing."
)

if __name__ == "__main__":
    from .command import run

    sys.exit(run("new_users", DESCRIPTION, _args, _main))
