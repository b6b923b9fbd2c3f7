"""Trains the six models on the same sessions and writes Table I, Table II and the tests."""

from __future__ import annotations

import json
import time
from pathlib import Path

from .classical import CLASSICAL, CLASSICAL_NAMES, fit_predict
from .evaluate import markdown_table1, markdown_table2, prediction_errors, stats_tests, table1, table2
from .metric import error_unit
from .trained import TrainedModel

__all__ = ["run_benchmark"]

NAMES = {
    "tcn": "TCN",
    "fcnn": "FC-NN",
    "fcnn5": "5xFC-NN",
    "cnn": "CNN",
    "lstm": "LSTM",
    "transformer": "Transformer",
    **CLASSICAL_NAMES,
}


def run_benchmark(args, train, test, norm, tcfg) -> str:
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # Early stopping watches the last training session, never the held-out test sessions.
    train, val = (train[:-1], train[-1:]) if len(train) > 1 else (train, [])
    errors: dict = {}
    timings: dict[str, dict] = {}
    for kind in args.archs.split(","):
        if kind in CLASSICAL:  # trained on the same training sessions (the validation one left out too)
            t0 = time.perf_counter()
            errors[NAMES[kind]] = prediction_errors(fit_predict(kind, train, test, tcfg.seed), test)
            timings[NAMES[kind]] = {"train_s": time.perf_counter() - t0, "epochs": 0}
            continue
        ckpt = out / f"{kind}.pt"
        if getattr(args, "resume", False) and ckpt.exists():  # trained by an earlier, interrupted run
            model = TrainedModel.load(ckpt)
            timings[NAMES[kind]] = {"train_s": None, "epochs": len(model.meta.get("history", [])), "resumed": True}
            errors[NAMES[kind]] = model.errors(test)
            continue
        t0 = time.perf_counter()
        model = TrainedModel.fit(kind, train, val, tcfg, norm, progress=not args.no_progress)
        timings[NAMES[kind]] = {"train_s": time.perf_counter() - t0, "epochs": len(model.meta["history"])}
        model.save(ckpt)
        errors[NAMES[kind]] = model.errors(test)
    unit = error_unit(train + test)
    t1 = table1(errors, unit)
    tests = stats_tests(errors, unit=unit)
    t2 = table2(errors["TCN"], list(test[0].label_names) or None) if "TCN" in errors else {}
    result = {
        "unit": unit,
        "table1": t1,
        "table2": t2,
        "tests": tests,
        "timings": timings,
        "train_sessions": len(train),
        "test_sessions": len(test),
        "train_frames": sum(len(s) for s in train),
        "test_frames": sum(len(s) for s in test),
    }
    (out / "benchmark.json").write_text(json.dumps(result, indent=1))
    md = (
        f"Train sessions: {len(train)} ({result['train_frames']} frames); held-out: {len(test)} "
        f"({result['test_frames']} frames)\n\n## Table I\n\n{markdown_table1(t1, tests, unit)}\n"
    )
    if t2:
        md += f"\n## Table II (TCN)\n\n{markdown_table2(t2, unit)}\n"
    (out / "benchmark.md").write_text(md)
    return md
