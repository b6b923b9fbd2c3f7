"""`make model`: the shipped demo model from recordings (the Makefile records them on the emulator:
the train user's protocol sessions plus gestures and grasps) -> TCN -> ONNX window and step models
(each under 5 MB) with a JSON report beside them, and the checkpoint that Table III fine-tunes.
Trained without augmentation and with the recipe's label lead (50 ms, chosen by the tasks on
validation seeds: docs/RESULTS.md, "The label lead and the tasks"): with the band's physics as
augmentation the protocol error fell (validation 11.2 deg from 12.2) but Table III's new users held
fewer tasks before fine-tuning (docs/RESULTS.md, "Augmentation and the tasks"), so the shipped model
is the one the tasks prefer; `--augment physics --label-lead-ms 25` makes the other.
`--adapt film --name tcn_film --label-lead-ms 0` makes the shipped donning-adapted TCN: the same data
and training without the lead, conditioned on each donning's first minute (lower errors on new
donnings and new users, fewer tasks held: docs/RESULTS.md, "The shipped models on new donnings, new
users and the tasks")."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from . import demo_recipe as recipe
from .augment import parse_augment
from .config import TrainConfig
from .data import load_recordings
from .trained import TrainedModel


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--data",
        nargs="+",
        default=[str(p) for p in recipe.recordings(".")],
        help="recordings (HDF5), sessions in file order (default: the recipe's: python -m model_export.demo_recipe)",
    )
    ap.add_argument(
        "--val-session",
        type=int,
        default=recipe.VAL_SESSION,
        help="1-based index of the session held out for validation (default: the recipe's)",
    )
    ap.add_argument("--epochs", type=int, default=recipe.EPOCHS)
    ap.add_argument("--augment", default="none", help="augment.py: 'none' (default; see above), 'physics' or key=value")
    ap.add_argument(
        "--label-lead-ms",
        type=float,
        default=recipe.LABEL_LEAD_MS,
        help="label lead (train.lead_labels; default: the recipe's)",
    )
    ap.add_argument("--arch", default=recipe.ARCH, help="the network (default: the recipe's)")
    ap.add_argument(
        "--adapt", default="none", help="how it adapts to a new donning (telefmg train --adapt); default none"
    )
    ap.add_argument("--name", default="tcn_demo", help="the files' stem (default tcn_demo)")
    ap.add_argument("--onnx-out", required=True, help="folder for NAME.{window,step}.onnx, .fmgm and .json")
    ap.add_argument("--model-out", required=True, help="NAME.pt to write")
    args = ap.parse_args(argv)
    t0 = time.time()
    sessions = load_recordings(args.data)
    train, val = recipe.split(sessions, args.val_session)
    augment = parse_augment(args.augment).as_dict()
    tcfg = TrainConfig(epochs=args.epochs, seed=recipe.SEED, augment=augment, label_lead_s=args.label_lead_ms / 1e3)
    model = TrainedModel.new(args.arch, train, seed=recipe.SEED, adaptation=args.adapt)
    res = model.train(tcfg, train, val, progress=True)
    val_err = float(model.errors(val).mean())
    out = Path(args.onnx_out)
    out.mkdir(parents=True, exist_ok=True)
    model.save(args.model_out)
    paths = model.export(
        out,
        args.name,
        {
            "trained_on": "hil_sim train user, protocol + tasks scenarios",
            "augment": args.augment,
            "label_lead_ms": f"{args.label_lead_ms:g}",
            "adapt": args.adapt,
        },
    )
    report = {
        "validation_error_deg": val_err,
        "epochs": len(res["history"]),
        "augment": augment,
        "label_lead_ms": args.label_lead_ms,
        "arch": args.arch,
        "adapt": args.adapt,
        "train_sessions": len(train),
        "train_frames": sum(len(s) for s in train),
        "seconds": time.time() - t0,
        "files": {k: v.name for k, v in paths.items()},
        "sizes_bytes": {k: v.stat().st_size for k, v in paths.items()},
    }
    from .device_blob import blob_from_step_onnx

    if "step" in paths and model.adapts_by.on_band:  # the band's own (int8): what it can run
        (out / f"{args.name}.fmgm").write_bytes(blob_from_step_onnx(paths["step"]))
    (out / f"{args.name}.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps(report))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
