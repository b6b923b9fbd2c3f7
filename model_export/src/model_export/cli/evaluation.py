"""`telefmg evaluate | benchmark | importance | external-check`: how good models are, on held-out
sessions of the recordings and on external FlexGrid data."""

from __future__ import annotations

import json
from pathlib import Path

from telefmg.cliargs import OldSpelling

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
        "external-check", help="the models on external FlexGrid CSVs beside the mean, ridge and tree ensembles"
    )
    p.add_argument("--dir", required=True, help="a folder of OpenMuscle FlexGrid CSVs")
    p.add_argument("--out", required=True, help="directory for the JSON and the table")
    train_args(p)
    p.set_defaults(func=cmd_external)


def cmd_evaluate(args) -> int:
    from ..data import load_recordings, split_sessions
    from ..evaluate import markdown_table2, table2
    from ..trained import TrainedModel

    model = TrainedModel.load(args.model)
    sessions = load_recordings(args.data, label=args.label)
    test = sessions if args.all_sessions else split_sessions(sessions, args.test_sessions)[1]
    err = model.errors(test)
    t2 = table2(err)
    out = {"mean_deg": float(err.mean()), "std_deg": float(err.mean(1).std()), "table2": t2}
    print(json.dumps(out) if args.json else f"mean error {out['mean_deg']:.2f} deg\n\n{markdown_table2(t2)}")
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


def cmd_external(args) -> int:
    from ..external_check import run_external_check

    print(run_external_check(args.dir, args.out, train_config(args), progress=not args.no_progress))
    return 0
