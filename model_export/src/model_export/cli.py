"""`telefmg train | evaluate | benchmark | finetune | importance | export | external-check | sim-calibrate | study`."""

from __future__ import annotations

import json
from pathlib import Path

from telefmg.cliargs import whole

from .cli_common import EPOCHS, LR, data_args, load_split, train_args, train_config

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("train", help="train a model on recordings")
    data_args(p)
    train_args(p)
    p.add_argument(
        "--model", default="tcn", choices=["tcn", "fcnn", "fcnn5", "cnn", "lstm", "transformer"], help="architecture"
    )
    p.add_argument("--out", required=True, help="checkpoint file (.pt)")
    p.add_argument(
        "--nproc",
        type=whole(1, 256, "a process count"),
        default=1,
        help="data-parallel workers (DistributedDataParallel: gloo on CPU, NCCL on GPUs), each on its share of "
        "the sessions and of every batch; under torchrun, the group torchrun started",
    )
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("evaluate", help="error of a checkpoint on held-out sessions (Table II)")
    data_args(p)
    p.add_argument("--checkpoint", required=True, help="a .pt from train")
    p.add_argument("--all-sessions", action="store_true", help="evaluate on every session (e.g. another user)")
    p.add_argument("--json", action="store_true", help="the result as JSON")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser(
        "benchmark", help="train the six models and four classical baselines; Table I, Table II, ANOVA and Tukey"
    )
    data_args(p, test_default=5)
    train_args(p)
    p.add_argument(
        "--models",
        default="tcn,fcnn,fcnn5,cnn,lstm,transformer,mean,ridge,rf,gbm",
        help="comma-separated: the six neural models and the classical mean, ridge, rf (random forest), gbm",
    )
    p.add_argument("--out", required=True, help="directory for tables, JSON and checkpoints")
    p.add_argument("--resume", action="store_true", help="reuse checkpoints already in --out instead of retraining")
    p.set_defaults(func=cmd_benchmark)

    p = sub.add_parser("finetune", help="fine-tune on a new user: error against 1, 2, 5, 10 %% of the base data")
    p.add_argument("--checkpoint", required=True, help="the base model (.pt)")
    p.add_argument(
        "--base-frames", type=whole(1, None, "a frame count"), required=True, help="frames in the base training set"
    )
    p.add_argument("--user-data", nargs="+", required=True, help="new user's recordings; last session is the test")
    p.add_argument("--fractions", default="0.01,0.02,0.05,0.1", help="comma-separated shares of the base data")
    p.add_argument("--epochs", type=EPOCHS, default=8, help="fine-tuning epochs")
    p.add_argument("--lr", type=LR, default=1e-5, help="fine-tuning learning rate")
    p.add_argument("--label", default="angles", choices=["angles", "true_angles"], help="which labels to fit")
    p.add_argument(
        "--trainer-epochs",
        action="store_true",
        help="count epochs as the trainer does (a few big batches) and let batch norm follow the new data, "
        "as the first fine-tuning did; default: the paper's epoch (every window once, 32 a step), batch norm frozen",
    )
    p.add_argument(
        "--spread",
        type=whole(1, 1000, "a run count"),
        default=1,
        metavar="RUNS",
        help="take each share as RUNS equal runs spread over the recordings, so that it holds every phase "
        "of the protocol (default 1: the first frames, in order)",
    )
    p.add_argument("--out", required=True, help="directory for the JSON and the PNG")
    p.set_defaults(func=cmd_finetune)

    p = sub.add_parser("importance", help="permutation feature importance per sensor (table + heatmap PNG)")
    data_args(p)
    p.add_argument("--checkpoint", required=True, help="a .pt from train")
    p.add_argument("--out", required=True, help="directory")
    p.set_defaults(func=cmd_importance)

    p = sub.add_parser("export", help="export a checkpoint to ONNX (window model; TCN also a streaming step model)")
    p.add_argument("--checkpoint", required=True, help="a .pt from train")
    p.add_argument("--out", required=True, help="directory")
    p.add_argument("--name", default="model", help="file name stem: NAME.window.onnx, NAME.step.onnx")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser(
        "external-check", help="the models on external FlexGrid CSVs beside the mean, ridge and tree ensembles"
    )
    p.add_argument("--dir", required=True, help="a folder of OpenMuscle FlexGrid CSVs")
    p.add_argument("--out", required=True, help="directory for the JSON and the table")
    train_args(p)
    p.set_defaults(func=cmd_external)

    p = sub.add_parser(
        "sim-calibrate",
        help="fit the emulator's severity to the paper's FC-NN error (13.3 deg) on the paper's protocol",
        description="Records the paper's protocol on the emulator (train user, 15 + 5 sessions of 25,530 "
        "frames), trains the FC-NN and bisects the one severity of the non-idealities toward 13.3 deg; "
        "prints the fitted parameters and writes them as JSON. Needs telefmg-sim; about a minute a try.",
    )
    p.add_argument("--out", required=True, help="JSON to write (the shipped one: hil_sim/src/hil_sim/calibration.json)")
    p.add_argument("--iterations", type=whole(1, 20, "an iteration count"), default=6, help="bisection steps")
    p.add_argument("--epochs", type=EPOCHS, default=8, help="FC-NN training epochs per try")
    p.add_argument("--jobs", type=whole(1, 64, "a job count"), default=2, help="sessions generated in parallel")
    p.set_defaults(func=cmd_sim_calibrate)
    from . import cli_new_users, cli_study

    for extra in (cli_new_users, cli_study):
        extra.register(sub)


def cmd_train(args) -> int:
    import os

    from .data import data_hash
    from .distributed import train_parallel, under_torchrun
    from .registry import build_model, default_config, save_checkpoint
    from .train import train_model

    train, test, norm = load_split(args)
    rows, cols = train[0].x.shape[1:]
    cfg = default_config(args.model, rows, cols, train[0].y.shape[1])
    model = build_model(cfg, args.seed)
    if args.nproc > 1 or under_torchrun():
        result = train_parallel(args.nproc, model, cfg, train_config(args), train, test, norm, not args.no_progress)
        if int(os.environ.get("RANK", "0")) != 0:
            return 0  # under torchrun, rank 0 writes the checkpoint
    else:
        result = train_model(model, cfg, train_config(args), train, test, norm, progress=not args.no_progress)
    meta = {
        "rate_hz": train[0].rate_hz,
        "data_hash": data_hash(train),
        "train_frames": sum(len(s) for s in train),
        "sessions": [s.name for s in train],
        "history": result["history"],
    }
    save_checkpoint(args.out, model, cfg, norm.as_dict(), meta)
    print(
        json.dumps(
            {
                "checkpoint": args.out,
                "best_val_loss": result["best_val_loss"],
                "epochs": len(result["history"]),
                "device": result["device"],
            }
        )
    )
    return 0


def cmd_evaluate(args) -> int:
    from .data import Normalizer, load_recordings, split_sessions
    from .evaluate import angle_errors, markdown_table2, table2
    from .registry import load_checkpoint

    model, cfg, norm_d, _ = load_checkpoint(args.checkpoint)
    sessions = load_recordings(args.data, label=args.label)
    test = sessions if args.all_sessions else split_sessions(sessions, args.test_sessions)[1]
    err = angle_errors(model, cfg, test, Normalizer.from_dict(norm_d))
    t2 = table2(err)
    out = {"mean_deg": float(err.mean()), "std_deg": float(err.mean(1).std()), "table2": t2}
    print(json.dumps(out) if args.json else f"mean error {out['mean_deg']:.2f} deg\n\n{markdown_table2(t2)}")
    return 0


def cmd_benchmark(args) -> int:
    from telefmg.errors import ErrorCode, TeleFMGError

    from .benchmark import NAMES, run_benchmark

    unknown = [k for k in args.models.split(",") if k not in NAMES]
    if unknown:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"unknown model(s) {', '.join(unknown)} in --models; choose from {','.join(NAMES)}"
        )
    train, test, norm = load_split(args)
    md = run_benchmark(args, train, test, norm, tcfg=train_config(args))
    print(md)
    return 0


def cmd_finetune(args) -> int:
    from .data import Normalizer, load_recordings, split_sessions
    from .finetune import finetune_curve, plot_curve
    from .registry import load_checkpoint

    model, cfg, norm_d, _ = load_checkpoint(args.checkpoint)
    sessions = load_recordings(args.user_data, label=args.label)
    new_train, new_test = split_sessions(sessions, 1)
    curve = finetune_curve(
        model,
        cfg,
        Normalizer.from_dict(norm_d),
        args.base_frames,
        new_train,
        new_test,
        tuple(float(f) for f in args.fractions.split(",")),
        args.epochs,
        args.lr,
        paper_recipe=not args.trainer_epochs,
        pieces=args.spread,
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "finetune.json").write_text(json.dumps(curve, indent=1))
    plot_curve({sessions[0].user or "new user": curve}, str(out / "finetune.png"))
    print(json.dumps(curve))
    return 0


def cmd_importance(args) -> int:
    from .data import Normalizer, load_recordings, split_sessions
    from .importance import importance_heatmap, permutation_importance
    from .registry import load_checkpoint

    model, cfg, norm_d, _ = load_checkpoint(args.checkpoint)
    test = split_sessions(load_recordings(args.data, label=args.label), args.test_sessions)[1]
    imp = permutation_importance(model, cfg, test, Normalizer.from_dict(norm_d))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "importance.json").write_text(json.dumps({"E_percent": imp.tolist()}))
    importance_heatmap(imp, str(out / "importance.png"))
    lines = ["| row | " + " | ".join(f"s{c}" for c in range(imp.shape[1])) + " |", "|---" * (imp.shape[1] + 1) + "|"]
    lines += [f"| {r} | " + " | ".join(f"{v:.1f}" for v in imp[r]) + " |" for r in range(imp.shape[0])]
    (out / "importance.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


def cmd_export(args) -> int:
    from .export import export_onnx
    from .registry import load_checkpoint

    model, cfg, norm, meta = load_checkpoint(args.checkpoint)
    paths = export_onnx(model, cfg, norm, args.out, meta.get("rate_hz", 40.0), meta.get("data_hash", ""), args.name)
    print(json.dumps({k: str(v) for k, v in paths.items()}))
    return 0


def cmd_external(args) -> int:
    from .external_check import run_external_check

    print(run_external_check(args.dir, args.out, train_config(args), progress=not args.no_progress))
    return 0


def cmd_sim_calibrate(args) -> int:
    from .sim_calibration import PaperProtocol, calibrate, main_log

    calibrate(PaperProtocol(epochs=args.epochs, jobs=args.jobs), Path(args.out), args.iterations, log=main_log)
    return 0
