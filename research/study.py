"""Studies on one split, every variant trained and scored side by side (`python -m research.study`):
- `augment`: the TCN and the FC-NN without augmentation, with each physical transform alone
  (augment.py) and with all of them;
- `tcn`: what the TCN's result depends on: receptive field (kernel, dilations), dilation itself,
  one frame only, input noise, and augmentation;
- `combined`: the two that helped the TCN most, together, beside the best of the others.
Each variant's error is its mean over the held-out frames; the paired figure is the change against
the study's first variant per held-out session (mean and s.d. over sessions), so a donning that is
hard for every model does not hide a difference."""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from model_export.augment import PHYSICS, Augment
from model_export.classical import CLASSICAL, fit_predict
from model_export.config import TrainConfig
from model_export.evaluate import WARMUP, prediction_errors
from model_export.registry import build_model, default_config
from model_export.trained import TrainedModel

__all__ = ["STUDIES", "run_study"]

_PHYS = PHYSICS.as_dict()
_ONE = {k: Augment(**{k: v}).as_dict() for k, v in _PHYS.items() if k not in ("circular", "bands")}

# name -> (model kind, ModelConfig overrides, TrainConfig overrides)
STUDIES: dict[str, dict[str, tuple[str, dict, dict]]] = {
    "augment": {
        "TCN, none": ("tcn", {}, {}),
        **{f"TCN, {k.split('_')[0]}": ("tcn", {}, {"augment": v}) for k, v in _ONE.items()},
        "TCN, all": ("tcn", {}, {"augment": _PHYS}),
        "FC-NN, none": ("fcnn", {}, {}),
        "FC-NN, all": ("fcnn", {}, {"augment": _PHYS}),
        "random forest": ("rf", {}, {}),
    },
    "tcn": {
        "TCN (paper: kernel 10, dilations 1,2,4; 64 frames)": ("tcn", {}, {}),
        "one frame (kernel 1)": ("tcn", {"kernel": 1, "dilations": (1,)}, {}),
        "short field (kernel 4, 1,2,4; 22 frames)": ("tcn", {"kernel": 4}, {}),
        "no dilation (kernel 10, 1,1,1; 28 frames)": ("tcn", {"dilations": (1, 1, 1)}, {}),
        "long field (kernel 10, 1,2,4,8; 136 frames)": ("tcn", {"dilations": (1, 2, 4, 8)}, {}),
        "no noise augmentation": ("tcn", {}, {"noise_std": 0.0}),
        "physics augmentation": ("tcn", {}, {"augment": _PHYS}),
        "FC-NN": ("fcnn", {}, {}),
        "FC-NN, physics augmentation": ("fcnn", {}, {"augment": _PHYS}),
        "random forest": ("rf", {}, {}),
    },
    "combined": {
        "TCN (paper)": ("tcn", {}, {}),
        "TCN, long field + physics augmentation": ("tcn", {"dilations": (1, 2, 4, 8)}, {"augment": _PHYS}),
        "FC-NN, physics augmentation": ("fcnn", {}, {"augment": _PHYS}),
        "random forest": ("rf", {}, {}),
    },
}


def _session_means(err: np.ndarray, test) -> list[float]:
    out, start = [], 0
    for s in test:
        n = len(s) - WARMUP
        out.append(float(err[start : start + n].mean()))
        start += n
    return out


def run_study(name: str, train, test, norm, tcfg: TrainConfig, out: str, progress: bool, log=print) -> str:
    if name not in STUDIES:
        raise KeyError(name)
    path = Path(out)
    path.mkdir(parents=True, exist_ok=True)
    rows, cols = train[0].x.shape[1:]
    fit, val = (train[:-1], train[-1:]) if len(train) > 1 else (train, [])
    results: dict[str, dict] = {}
    for label, (kind, model_over, train_over) in STUDIES[name].items():
        t0 = time.perf_counter()
        if kind in CLASSICAL:
            err = prediction_errors(fit_predict(kind, fit, test, tcfg.seed), test)
            epochs = 0
        else:
            cfg = dataclasses.replace(default_config(kind, rows, cols, train[0].y.shape[1]), **model_over)
            model = TrainedModel(build_model(cfg, tcfg.seed), cfg, norm)
            res = model.train(dataclasses.replace(tcfg, **train_over), fit, val, progress)
            err, epochs = model.errors(test), len(res["history"])
        results[label] = {
            "mean_deg": float(err.mean()),
            "per_session_deg": _session_means(err, test),
            "epochs": epochs,
            "train_s": time.perf_counter() - t0,
        }
        log(f"{label}: {err.mean():.2f} deg ({epochs} epochs, {time.perf_counter() - t0:.0f} s)")
    first = np.array(next(iter(results.values()))["per_session_deg"])
    for r in results.values():
        change = 100 * (np.array(r["per_session_deg"]) - first) / first
        r["change_percent_mean"], r["change_percent_sd"] = float(change.mean()), float(change.std(ddof=1))
    report = {"study": name, "train_sessions": len(fit), "test_sessions": len(test), "variants": results}
    (path / f"study_{name}.json").write_text(json.dumps(report, indent=1))
    md = [f"Study `{name}`: {len(fit)} training sessions, 1 validation, {len(test)} held out.", ""]
    md += ["| variant | error (deg) | change vs first, per session (%) | epochs |", "|---|---|---|---|"]
    for label, r in results.items():
        md.append(
            f"| {label} | {r['mean_deg']:.2f} | {r['change_percent_mean']:+.1f} +- {r['change_percent_sd']:.1f} | "
            f"{r['epochs']} |"
        )
    text = "\n".join(md) + "\n"
    (path / f"study_{name}.md").write_text(text)
    return text


def _args(p) -> None:
    from model_export.cli.common import data_args, train_args

    data_args(p, test_default=5)
    train_args(p)
    p.add_argument("--study", required=True, choices=tuple(STUDIES), help="which variants")
    p.add_argument("--out", required=True, help="directory for the JSON and the table")


def _main(args) -> int:
    from model_export.cli.common import load_split, train_config

    train, test, norm = load_split(args)
    print(run_study(args.study, train, test, norm, train_config(args), args.out, progress=not args.no_progress))
    return 0


DESCRIPTION = (
    "Trains every variant of the study on the same sessions (the last training session for early stopping) and "
    "scores it on the held-out ones; writes study_NAME.json and .md into --out. The paper's recipe: --epochs 10 "
    "--max-steps 300 (docs/RESULTS.md). --augment applies to the variants that set no augmentation of their own."
)

if __name__ == "__main__":
    import sys

    from .command import run

    sys.exit(run("study", DESCRIPTION, _args, _main))
