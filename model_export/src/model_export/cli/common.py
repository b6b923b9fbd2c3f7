"""Arguments and loading shared by the model commands (and the studies in research/)."""

from __future__ import annotations

from telefmg.cli.args import SEED, OldSpelling, number, whole

__all__ = ["EPOCHS", "LR", "data_args", "train_args", "model_arg", "load_split", "train_config"]

EPOCHS = whole(1, 10000, "an epoch count")
LR = number(above=0, hi=1, what="a learning rate")
LEAD_MS = number(lo=0, hi=1000, what="a label lead in ms")


def data_args(p, test_default: int = 1) -> None:
    p.add_argument("--data", nargs="+", required=True, help="recordings (HDF5) from `telefmg record` or `sim-dataset`")
    p.add_argument(
        "--test-sessions",
        type=whole(0, 10000, "a session count"),
        default=test_default,
        help="last N sessions held out",
    )
    p.add_argument(
        "--label",
        default="angles",
        choices=["angles", "true_angles"],
        help="glove angles (default) or, for emulator data, the virtual hand's exact angles",
    )


def model_arg(p, what: str = "a .pt from `telefmg train`") -> None:
    """--model: a trained model's file (the spelling every command uses for a file to run)."""
    p.add_argument("--model", "--checkpoint", action=OldSpelling, old=("--checkpoint",), required=True, help=what)


def train_args(p) -> None:
    p.add_argument("--epochs", type=EPOCHS, default=30, help="training epochs (early stopping may end sooner)")
    p.add_argument("--lr", type=LR, default=1e-3, help="learning rate")
    p.add_argument(
        "--max-steps", type=whole(0, None, "a step count"), default=0, help="cap steps per epoch (0: full passes)"
    )
    p.add_argument("--seed", type=SEED, default=0, help="seeds weights and batches")
    p.add_argument("--device", default="auto", choices=["auto", "cpu", "cuda"], help="where to train")
    p.add_argument("--augment", default="none", help="'physics', 'none' or e.g. 'rotation=6,dropout=0.02' (augment.py)")
    p.add_argument(
        "--label-lead-ms",
        type=LEAD_MS,
        default=0.0,
        help="learn the glove's label this much later, undoing its delay (model_export/README.md)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def load_split(args):
    """data_args' recordings split into training and held-out sessions (model_export.data.load_split)."""
    from ..data import load_split as load

    return load(args.data, args.test_sessions, args.label)


def train_config(args):
    from ..augment import parse_augment
    from ..config import TrainConfig

    return TrainConfig(
        epochs=args.epochs,
        lr=args.lr,
        max_steps_per_epoch=args.max_steps,
        seed=args.seed,
        device=args.device,
        augment=parse_augment(args.augment).as_dict(),
        label_lead_s=args.label_lead_ms / 1e3,
    )
