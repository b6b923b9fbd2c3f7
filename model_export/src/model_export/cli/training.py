"""`telefmg train | finetune | export`: a model from recordings, adapted to a new user, made runnable."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from telefmg.cli.args import OldSpelling, whole
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.inference.adaptations import ADAPTATIONS, NONE, adaptation

from ..config import MODEL_KINDS
from .common import EPOCHS, LR, data_args, load_split, model_arg, train_args, train_config

__all__ = ["register"]


def register(sub) -> None:
    p = sub.add_parser("train", help="train a model on recordings")
    data_args(p)
    train_args(p)
    p.add_argument(
        "--arch",
        "--model",
        action=OldSpelling,
        old=("--model",),
        default="tcn",
        choices=MODEL_KINDS,
        help="architecture",
    )
    p.add_argument(
        "--adapt",
        default="coral",
        choices=["none", *ADAPTATIONS],
        help="how the model copes with each new donning: coral (features aligned between the training "
        "donnings, runs as a plain model, on the band too; the ladder's choice on its validation donning), "
        "donning (each donning standardised by its unlabeled first minute, runs live), film (that "
        "standardisation re-scaled per cell from a summary of the minute, runs live), adabn (normalisation "
        "and batch norm re-estimated; offline only) or none (docs/RESULTS.md)",
    )
    p.add_argument("--out", required=True, help="the trained model (.pt)")
    p.add_argument(
        "--nproc",
        type=whole(1, 256, "a process count"),
        default=1,
        help="data-parallel workers (DistributedDataParallel: gloo on CPU, NCCL on GPUs), each on its share of "
        "the sessions and of every batch; under torchrun, the group torchrun started",
    )
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("finetune", help="fine-tune on a new user: error against 1, 2, 5, 10 %% of the base data")
    model_arg(p, "the base model (.pt)")
    p.add_argument(
        "--base-training-frames",
        "--base-frames",
        action=OldSpelling,
        old=("--base-frames",),
        type=whole(1, None, "a frame count"),
        required=True,
        help="frames in the base model's training set (the shares are of this)",
    )
    p.add_argument(
        "--data",
        "--user-data",
        action=OldSpelling,
        old=("--user-data",),
        nargs="+",
        required=True,
        help="the new user's recordings; the last session is the test",
    )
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
        "of the protocol (1: the first frames, in order)",
    )
    p.add_argument("--out", required=True, help="directory for the JSON and the PNG")
    p.add_argument(
        "--model-out",
        default=None,
        metavar="PATH",
        help="also fine-tune on all of the user's recordings but the test session, a minute of them kept aside: "
        "stopped at the epoch that minute likes best and refused unless it got better (the base model is then "
        "written unchanged); writes PATH.pt, its ONNX and PATH.json saying which",
    )
    p.set_defaults(func=cmd_finetune)

    p = sub.add_parser(
        "export",
        help="export a model to ONNX (window model; TCN also a streaming step model), or with --on-device "
        "a TCN as the blob the band runs itself",
    )
    model_arg(p, "a .pt from `telefmg train` (with --on-device also a NAME.step.onnx)")
    p.add_argument("--out", required=True, help="directory (with --on-device: the blob's file, e.g. MODEL.fmgm)")
    p.add_argument("--name", default="model", help="file name stem: NAME.window.onnx, NAME.step.onnx")
    p.add_argument(
        "--on-device",
        action="store_true",
        help="write the model blob the band's firmware runs (protocol/PROTOCOL.md, 'Model blob') instead of ONNX",
    )
    p.add_argument(
        "--weights",
        choices=("int8", "float32"),
        default="int8",
        help="with --on-device: the projection and taps as int8 with a scale per row (default: a quarter of "
        "the size, within 0.5 deg of float32 on the shipped model) or all float32",
    )
    p.set_defaults(func=cmd_export)


def cmd_train(args) -> int:
    import os

    from ..distributed import train_parallel, under_torchrun
    from ..trained import TrainedModel

    train, test, norm = load_split(args)
    kind = adaptation(args.adapt)
    if (args.nproc > 1 or under_torchrun()) and not kind.data_parallel:
        parallel = ", ".join(a.name for a in ADAPTATIONS.values() if a.data_parallel)
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"--adapt {kind.name} trains on one process only: drop --nproc or adapt by {parallel}",
        )
    adapt = None if kind is NONE else kind.name
    model = TrainedModel.new(args.arch, train, args.seed, None if kind.standardises_donning else norm, adapt)
    if args.nproc > 1 or under_torchrun():
        seen, seen_test = model.seen(train), model.seen(test)  # what TrainedModel.train feeds the network
        result = train_parallel(
            args.nproc,
            model.net,
            model.config,
            train_config(args),
            seen,
            seen_test,
            model.norm,
            not args.no_progress,
            model.align_weight,
        )
        if int(os.environ.get("RANK", "0")) != 0:
            return 0  # under torchrun, rank 0 writes the model
        model.record_training(train, result["history"])
    else:
        result = model.train(train_config(args), train, test, progress=not args.no_progress)
    model.save(args.out)
    print(
        json.dumps(
            {
                "model": args.out,
                "best_val_loss": result["best_val_loss"],
                "epochs": len(result["history"]),
                "device": result["device"],
            }
        )
    )
    return 0


def cmd_finetune(args) -> int:
    from ..data import load_recordings, split_sessions
    from ..finetune import finetune_curve, plot_curve
    from ..trained import TrainedModel

    sessions = load_recordings(args.data, label=args.label)
    new_train, new_test = split_sessions(sessions, 1)
    curve = finetune_curve(
        TrainedModel.load(args.model),
        args.base_training_frames,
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
    if args.model_out:
        _guarded_model(args, new_train, new_test)
    return 0


def _guarded_model(args, new_train, new_test) -> None:
    from ..guarded_finetune import guarded_finetune
    from ..trained import TrainedModel

    base = TrainedModel.load(args.model)
    paper = not args.trainer_epochs  # the same recipe as the curve's
    res = guarded_finetune(base, new_train, epochs=args.epochs, lr=args.lr, paper_epochs=paper, freeze_batchnorm=paper)
    record = {"kind": "guarded fine-tuning", "source": str(args.model), **res.summary()}
    record["test_deg"] = {"base": round(float(base.errors(new_test).mean()), 2)}
    record["test_deg"]["written"] = round(float(res.model.errors(new_test).mean()), 2)
    res.model.calibration = record
    target = Path(args.model_out)
    target.parent.mkdir(parents=True, exist_ok=True)
    res.model.save(target.with_suffix(".pt"))
    paths = {k: str(v) for k, v in res.model.export(target.parent, target.name).items()}
    target.with_suffix(".json").write_text(
        json.dumps({"checkpoint": str(target.with_suffix(".pt")), **paths, **record}, indent=1)
    )
    verdict = (
        "kept" if res.kept else "refused: the validation minute got no better, the base model is written unchanged"
    )
    print(
        f"guarded fine-tuning {verdict} (validation minute {res.before:.2f} -> {res.after:.2f} deg); "
        f"use --model {paths.get('step', paths['window'])}",
        file=sys.stderr,
    )


def cmd_export(args) -> int:
    if args.on_device:
        from ..device_blob import write_device_blob

        out = Path(args.out)
        target = out / f"{args.name}.fmgm" if out.is_dir() else out
        print(json.dumps(write_device_blob(args.model, target, args.weights)))
        return 0
    from ..trained import TrainedModel

    paths = TrainedModel.load(args.model).export(args.out, args.name)
    print(json.dumps({k: str(v) for k, v in paths.items()}))
    return 0
