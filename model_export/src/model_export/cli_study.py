"""`telefmg study`: side-by-side variants on one split (study.py): augmentation, the TCN's ablation."""

from __future__ import annotations

__all__ = ["register", "STUDY_NAMES"]

# study.STUDIES' keys, named here so that building the CLI does not import torch (1 s of every command);
# tests/models/test_study.py holds the two equal
STUDY_NAMES = ("augment", "combined", "tcn")


def register(sub) -> None:
    from .cli_common import data_args, train_args

    p = sub.add_parser(
        "study",
        help="train variants side by side on one split: augmentation effects, or what the TCN's result depends on",
        description="Trains every variant of the study on the same sessions (the last training session for "
        "early stopping) and scores it on the held-out ones; writes study_NAME.json and .md into --out. "
        "The paper's recipe: --epochs 10 --max-steps 300 (docs/RESULTS.md). --augment applies to the variants "
        "that set no augmentation of their own.",
    )
    data_args(p, test_default=5)
    train_args(p)
    p.add_argument("--study", required=True, choices=STUDY_NAMES, help="which variants")
    p.add_argument("--out", required=True, help="directory for the JSON and the table")
    p.set_defaults(func=cmd_study)


def cmd_study(args) -> int:
    from .cli_common import load_split, train_config
    from .study import run_study

    train, test, norm = load_split(args)
    print(run_study(args.study, train, test, norm, train_config(args), args.out, progress=not args.no_progress))
    return 0
