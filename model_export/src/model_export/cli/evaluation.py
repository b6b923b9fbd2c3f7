"""`telefmg evaluate | benchmark | importance | ladder | external-check`: how good models are, on held-out
sessions of the recordings and on external FlexGrid data."""

from __future__ import annotations

import json
from pathlib import Path

from telefmg.cli.args import OldSpelling, whole
from telefmg.figures import merge_figures

from ..ladder_kinds import LADDER_KINDS, runnable
from .common import data_args, load_split, model_arg, train_args, train_config

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="error of a model on held-out sessions (Table II)")
    data_args(p)
    model_arg(p)
    p.add_argument("--all-sessions", action="store_true", help="evaluate on every session (e.g. another user)")
    p.add_argument("--json", action="store_true", help="the result as JSON")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser(
        "benchmark", help="train the six models and four classical baselines; Table I, Table II, ANOVA and Tukey"
    )
    data_args(p, test_default=5)
    train_args(p)
    p.add_argument(
        "--archs",
        "--models",
        action=OldSpelling,
        old=("--models",),
        default="tcn,fcnn,fcnn5,cnn,lstm,transformer,mean,ridge,rf,gbm",
        help="comma-separated: the six neural architectures and the classical mean, ridge, rf (random forest), gbm",
    )
    p.add_argument("--out", required=True, help="directory for tables, JSON and the trained models")
    p.add_argument("--resume", action="store_true", help="reuse models already in --out instead of retraining")
    p.set_defaults(func=cmd_benchmark)

    p = sub.add_parser("importance", help="permutation feature importance per sensor (table + heatmap PNG)")
    data_args(p)
    model_arg(p)
    p.add_argument("--out", required=True, help="directory")
    p.set_defaults(func=cmd_importance)

    p = sub.add_parser(
        "ladder",
        help="every model on a random split, a temporal split, new donnings and new users, the donning "
        "adaptation beside them",
        description="The generalisation ladder (model_export/ladder.py): a random 30 %% of the frames, the last "
        "30 %% of each training donning, donnings never trained on, other users; each model's error with its "
        "s.d. over donnings and Tukey's HSD per row; the oracle that also trains on the test donnings' first "
        "70 %%; the unsupervised adaptations, one chosen on the validation donnings. Writes ladder.json and "
        "ladder.md; --results merges the figures into a JSON. Real data: `telefmg external-check`.",
    )
    p.add_argument("--data", required=True, help="a recording (HDF5, or from `telefmg import`), one session a donning")
    p.add_argument("--new-users", nargs="*", default=[], help="other users' recordings, scored only")
    p.add_argument(
        "--train-user",
        default=None,
        help="when --data holds several users (an import's): the one trained on (default the first); "
        "the others are scored as new users",
    )
    donnings = whole(1, 1000, "a donning count")
    p.add_argument("--val-donnings", type=donnings, default=2, help="donnings for early stopping and the choice")
    p.add_argument("--test-donnings", type=donnings, default=5, help="the last N donnings held out")
    p.add_argument(
        "--archs",
        default=",".join(LADDER_KINDS),
        help="comma-separated models; NAME+donning, NETWORK+adabn, +film, +coral adapt",
    )
    p.add_argument(
        "--label",
        default="angles",
        choices=["angles", "true_angles"],
        help="glove angles (default) or, for emulator data, the virtual hand's exact angles",
    )
    train_args(p)
    p.add_argument("--out", required=True, help="directory for ladder.json and ladder.md")
    p.add_argument("--results", default=None, help="merge the figures into this JSON (e.g. bench/results.json)")
    p.set_defaults(func=cmd_ladder)

    p = sub.add_parser(
        "external-check",
        help="the models on external data (FlexGrid CSVs, any import) beside the mean, ridge and trees",
    )
    p.add_argument(
        "--data",
        "--dir",
        action=OldSpelling,
        old=("--dir",),
        required=True,
        help="a folder of OpenMuscle FlexGrid CSVs, or a recording from `telefmg import` (any grid and labels)",
    )
    p.add_argument("--out", required=True, help="directory for the JSON and the table")
    p.add_argument("--results", default=None, help="merge flexgrid_loso_r2 into this JSON (e.g. bench/results.json)")
    train_args(p)
    p.set_defaults(func=cmd_external)


def cmd_evaluate(args) -> int:
    import numpy as np

    from ..data import load_recordings, split_sessions
    from ..evaluate import WARMUP, markdown_table2, prediction_errors, table2
    from ..metric import error_unit, key, r2_first, r2_score
    from ..trained import TrainedModel

    model = TrainedModel.load(args.model)
    sessions = load_recordings(args.data, label=args.label)
    test = sessions if args.all_sessions else split_sessions(sessions, args.test_sessions)[1]
    preds = [model.predict(s.x, s.rate_hz) for s in test]
    err = prediction_errors(preds, test)
    unit, u = error_unit(test), key(error_unit(test))
    r2 = r2_score(np.concatenate([s.y[WARMUP:] for s in test]), np.concatenate([p[WARMUP:] for p in preds]))
    t2 = table2(err, list(test[0].label_names) or None)
    out = {"unit": unit, f"mean_{u}": float(err.mean()), f"std_{u}": float(err.mean(1).std()), "r2": r2, "table2": t2}
    shown = unit or "each label's unit"
    mae = f"mean error {out[f'mean_{u}']:.2f} {shown}"
    line = f"R^2 {r2:.3f} ({mae})" if r2_first(unit) else f"{mae} (R^2 {r2:.3f})"
    print(json.dumps(out) if args.json else f"{line}\n\n{markdown_table2(t2, unit)}")
    return 0


def cmd_benchmark(args) -> int:
    from telefmg.errors import ErrorCode, TeleFMGError

    from ..benchmark import NAMES, run_benchmark

    unknown = [k for k in args.archs.split(",") if k not in NAMES]
    if unknown:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"unknown model(s) {', '.join(unknown)} in --archs; choose from {','.join(NAMES)}"
        )
    train, test, norm = load_split(args)
    print(run_benchmark(args, train, test, norm, tcfg=train_config(args)))
    return 0


def cmd_importance(args) -> int:
    from ..data import load_recordings, split_sessions
    from ..importance import importance_heatmap, permutation_importance
    from ..trained import TrainedModel

    test = split_sessions(load_recordings(args.data, label=args.label), args.test_sessions)[1]
    imp = permutation_importance(TrainedModel.load(args.model), test)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "importance.json").write_text(json.dumps({"E_percent": imp.tolist()}))
    importance_heatmap(imp, str(out / "importance.png"))
    lines = ["| row | " + " | ".join(f"s{c}" for c in range(imp.shape[1])) + " |", "|---" * (imp.shape[1] + 1) + "|"]
    lines += [f"| {r} | " + " | ".join(f"{v:.1f}" for v in imp[r]) + " |" for r in range(imp.shape[0])]
    (out / "importance.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def _check_ladder_kinds(kinds: tuple[str, ...]) -> None:
    """Each kind an architecture or classical model, plain or adapted by a kind that applies to it, and
    at least one plain model: the figures compare against the best of them."""
    from telefmg.errors import ErrorCode, TeleFMGError
    from telefmg.inference.adaptations import ADAPTATIONS

    from ..classical import CLASSICAL as classical
    from ..config import MODEL_KINDS

    bad = [k for k in kinds if not runnable(k)]
    if bad or not any("+" not in k for k in kinds):
        any_model = [a.name for a in ADAPTATIONS.values() if a.classical]
        networks = [a.name for a in ADAPTATIONS.values() if not a.classical]
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"--archs {','.join(kinds)}: "
            + (f"cannot run {', '.join(bad)}; " if bad else "no plain model to compare with; ")
            + f"give plain models ({', '.join((*MODEL_KINDS, *classical))}) and "
            + ", ".join(f"NAME+{a}" for a in any_model)
            + " or "
            + ", ".join(f"NETWORK+{a}" for a in networks),
        )


def cmd_ladder(args) -> int:
    import sys

    from telefmg.errors import ErrorCode, TeleFMGError

    from ..data import load_recordings
    from ..ladder import FIGURES, run_ladder

    kinds = tuple(k for k in args.archs.split(",") if k)
    _check_ladder_kinds(kinds)
    sessions = load_recordings([args.data], label=args.label)
    users = list(dict.fromkeys(s.user for s in sessions))
    if args.train_user is not None and args.train_user not in users:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"--train-user {args.train_user!r}: {args.data} holds {', '.join(users)}"
        )
    trained_on = args.train_user or users[0]
    others = [s for s in sessions if s.user != trained_on]  # an import's other users: the new-user row
    sessions = [s for s in sessions if s.user == trained_on]
    if others:
        print(f"ladder: trains on user {trained_on}; scores {len(others)} sessions of the other users", file=sys.stderr)
    n_test, n_val = args.test_donnings, args.val_donnings
    if len(sessions) < n_test + n_val + 2:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"{args.data} holds {len(sessions)} donnings; the ladder needs at least 2 to train on beside "
            f"--val-donnings {n_val} and --test-donnings {n_test}: record more sessions or hold out fewer",
        )
    train, val, test = sessions[: -n_test - n_val], sessions[-n_test - n_val : -n_test], sessions[-n_test:]
    new_users = others + (load_recordings(args.new_users, label=args.label) if args.new_users else [])
    res = run_ladder(
        train,
        val,
        test,
        new_users,
        train_config(args),
        args.out,
        kinds,
        log=lambda s: print(s, file=sys.stderr, flush=True),
        progress=not args.no_progress,
    )
    print((Path(args.out) / "ladder.md").read_text())
    if args.results:
        merge_figures(args.results, {k: round(res[k], 3) for k in FIGURES if k in res})
    return 0


def cmd_external(args) -> int:
    from ..external_check import run_external_check

    print(run_external_check(args.data, args.out, train_config(args), progress=not args.no_progress))
    if args.results:
        res = json.loads((Path(args.out) / "external_check.json").read_text())
        merge_figures(args.results, {"flexgrid_loso_r2": round(res["flexgrid_loso_r2"], 3)})
    return 0
