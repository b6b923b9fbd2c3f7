"""Honest check on real third-party data (a folder of FlexGrid CSVs or any `telefmg import` recording,
external.py): neural models beside the mean, ridge, a random forest and
gradient boosting, on exactly the same splits:
- within session, pooled: one model over every session's first 70 %, tested on the last 30 %;
- within session, per session: one model per session on the same cut;
- across sessions: the last three sessions held out;
- leave one session out: each session tested by a model of all the others.
Per-session and leave-one-out R^2 is the median over the folds whose test labels move.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .classical import CLASSICAL, fit_predict
from .data import Session, cut_session
from .external import INPUT_NORMS, Skipped, load_external
from .metric import r2_score
from .registry import build_model
from .trained import TrainedModel
from .tuned import fit_predict_tuned

__all__ = ["run_external_check", "r2_score", "flexgrid_loso_r2"]

NEURAL = ("tcn", "fcnn", "cnn", "fcnn_tuned")
PER_FOLD_NEURAL = ("tcn", "fcnn", "fcnn_tuned")  # the per-session and leave-one-out splits train many models
# trained across donnings to read a new one (conditioning.py, alignment.py): on the splits with several
# training sessions, not within one session
ACROSS_DONNINGS = ("fcnn+film", "fcnn+coral", "tcn+coral")


def _neural(kind: str, train: list[Session], test: list[Session], tcfg, progress: bool) -> list[np.ndarray]:
    """A network (ARCH or ARCH+ADAPTATION) trained on `train`; each test session read as one donning."""
    arch, _, adaptation = kind.partition("+")
    m = TrainedModel.new(arch, train, tcfg.seed, adaptation=adaptation or None)
    if arch == "tcn":
        m.config.kernel, m.config.dilations = 4, (1, 2, 4)  # ~9 Hz data: 22 frames = 2.4 s of history
        m.config.window = m.config.receptive_field
        m.net = build_model(m.config, tcfg.seed)
    m.train(type(tcfg)(**{**tcfg.as_dict(), "chunk": 96, "batch_chunks": 8, "batch_windows": 128}), train, [], progress)
    return [m.predict(s.x, s.rate_hz) for s in test]


def _predict(kind: str, train, test, tcfg, progress) -> list[np.ndarray]:
    if kind in CLASSICAL:
        return fit_predict(kind, train, test, tcfg.seed)
    if kind == "fcnn_tuned":  # tuned.py: quantile inputs, size and epochs by validation, five seeds
        return fit_predict_tuned(train, test, tcfg.seed, progress)
    return _neural(kind, train, test, tcfg, progress)


def _pooled(kinds, train, test, tcfg, progress) -> list[dict]:
    y = np.concatenate([s.y for s in test])
    out = []
    for kind in kinds:
        p = np.concatenate(_predict(kind, train, test, tcfg, progress))
        out.append({"model": kind, "r2": r2_score(y, p), "mae": float(np.abs(y - p).mean())})
    return out


STILL_TEST_SD = 0.1  # labels z-scored per session: a test part this still cannot measure R^2


def _folds(kinds, folds, tcfg, progress) -> list[dict]:
    """R^2 per fold (train sessions, one test session), median and mean over the folds whose test
    labels move (R^2 of a near-constant target is a division by ~0)."""
    usable = [(tr, te) for tr, te in folds if float(te.y.std(0).mean()) >= STILL_TEST_SD]
    out = []
    for kind in kinds:
        scores = [r2_score(te.y, _predict(kind, tr, [te], tcfg, progress)[0]) for tr, te in usable]
        out.append(
            {
                "model": kind,
                "r2": float(np.median(scores)),
                "r2_mean": float(np.mean(scores)),
                "folds": len(usable),
                "still_folds_left_out": len(folds) - len(usable),
            }
        )
    return out


COMPARED = ("rf", "fcnn", "fcnn_tuned")


def _compare_input_norms(directory: str, splits: dict, tcfg, progress: bool) -> list[dict]:
    """The random forest and the FC-NNs (the paper's and tuned.py's) on the same sessions under each
    per-session input normalisation; the default ("baseline") is the one `splits` already scored, so
    its rows are taken from there."""
    out = []
    for norm in INPUT_NORMS:
        if norm == "baseline":
            within = [r for r in splits["within session, pooled"] if r["model"] in COMPARED]
            loso = [r for r in splits["leave one session out"] if r["model"] in COMPARED]
        else:
            sessions = load_external(directory, input_norm=norm)
            cuts = [cut_session(s, 0.7) for s in sessions]
            folds = [(sessions[:i] + sessions[i + 1 :], s) for i, s in enumerate(sessions)]
            within = _pooled(COMPARED, [a for a, _ in cuts], [b for _, b in cuts], tcfg, progress)
            loso = _folds(COMPARED, folds, tcfg, progress)
        for w, lo in zip(within, loso, strict=True):
            out.append({"input_norm": norm, "model": w["model"], "within_pooled": w["r2"], "leave_one_out": lo["r2"]})
    return out


ALIGN_LAGS = range(-3, 4)  # frames; at ~9 Hz, +-0.33 s


def _alignment(sessions: list[Session], tcfg) -> list[dict]:
    """Label-to-grid alignment: the random forest's within-session R^2 with each grid frame paired with
    the label `lag` frames later (> 0: the labels trail the grid); the peak says how they line up."""
    out, rate = [], float(np.median([s.rate_hz for s in sessions]))
    for lag in ALIGN_LAGS:
        shifted = []
        for s in sessions:
            x, y = (s.x[: len(s) - lag], s.y[lag:]) if lag >= 0 else (s.x[-lag:], s.y[: len(s) + lag])
            shifted.append(Session(s.name, s.user, x, y, s.rate_hz))
        cuts = [cut_session(s, 0.7) for s in shifted]
        r = _pooled(("rf",), [a for a, _ in cuts], [b for _, b in cuts], tcfg, False)[0]
        out.append({"lag_frames": lag, "lag_ms": 1e3 * lag / rate, "rf_r2": r["r2"]})
    return out


RANDOM_KINDS = (*CLASSICAL, "fcnn")  # one-frame models: a random frame split leaves the others no sequences


def _random_frames(sessions: list[Session], seed: int, share: float = 0.3) -> tuple[list[Session], list[Session]]:
    """A random `share` of every session's frames held out (the ladder's optimistic first row)."""
    rng = np.random.default_rng(seed)
    train, test = [], []
    for s in sessions:
        held = rng.random(len(s)) < share
        train.append(Session(s.name, s.user, s.x[~held], s.y[~held], s.rate_hz))
        test.append(Session(s.name, s.user, s.x[held], s.y[held], s.rate_hz))
    return train, test


def flexgrid_loso_r2(result: dict) -> float:
    """The best leave-one-session-out R^2 (median over folds) among the donning-adapted models: inputs
    standardised by each session's first minute (donning.py), conditioned on it, or features aligned."""
    first_minute = [r["leave_one_out"] for r in result["input_normalisation"] if r["input_norm"] == "first_minute"]
    trained_in = [
        r["r2"] for r in result.get("splits", {}).get("leave one session out", []) if r["model"] in ACROSS_DONNINGS
    ]
    return max(first_minute + trained_in)


def run_external_check(directory: str, out: str, tcfg, progress: bool = False) -> str:
    skipped: list[Skipped] = []
    sessions = load_external(directory, skipped)
    cuts = [cut_session(s, 0.7) for s in sessions]
    kinds, fold_kinds = (*CLASSICAL, *NEURAL, *ACROSS_DONNINGS), (*CLASSICAL, *PER_FOLD_NEURAL)
    result: dict = {
        "sessions": len(sessions),
        "skipped": [{"session": s.name, "reason": s.reason} for s in skipped],
        "frames": sum(len(s) for s in sessions),
        "grid": list(sessions[0].x.shape[1:]),
        "labels": int(sessions[0].y.shape[1]),
        "splits": {
            "random frames, pooled (30 % held out)": _pooled(
                RANDOM_KINDS, *_random_frames(sessions, tcfg.seed), tcfg, progress
            ),
            "within session, pooled": _pooled(kinds, [a for a, _ in cuts], [b for _, b in cuts], tcfg, progress),
            "within session, per session": _folds(fold_kinds, [([a], b) for a, b in cuts], tcfg, progress),
            "across sessions (last 3)": _pooled(kinds, sessions[:-3], sessions[-3:], tcfg, progress),
            "leave one session out": _folds(
                (*fold_kinds, *ACROSS_DONNINGS),
                [(sessions[:i] + sessions[i + 1 :], s) for i, s in enumerate(sessions)],
                tcfg,
                progress,
            ),
        },
    }
    result["input_normalisation"] = _compare_input_norms(directory, result["splits"], tcfg, progress)
    result["flexgrid_loso_r2"] = flexgrid_loso_r2(result)
    result["label_alignment"] = _alignment(sessions, tcfg)
    Path(out).mkdir(parents=True, exist_ok=True)
    (Path(out) / "external_check.json").write_text(json.dumps(result, indent=1))
    lines = [
        f"{Path(directory).name}: {result['sessions']} sessions, {result['frames']} frames, grid "
        f"{result['grid'][0]}x{result['grid'][1]}, {result['labels']} labels (z-scored per session); "
        f"skipped: " + (", ".join(f"{s.name} ({s.reason})" for s in skipped) or "none"),
        "",
        "| split | model | R^2 (folds: median) | MAE (z), or folds: mean R^2 and folds used |",
        "|---|---|---|---|",
    ]
    for split, rows in result["splits"].items():
        for r in rows:
            extra = f"{r['mae']:.3f}" if "mae" in r else f"mean {r['r2_mean']:.3f}, {r['folds']} folds"
            lines.append(f"| {split} | {r['model']} | {r['r2']:.3f} | {extra} |")
    lines += ["", "| input normalisation | model | within session, pooled | leave one session out (median) |"]
    lines.append("|---|---|---|---|")
    for r in result["input_normalisation"]:
        lines.append(f"| {r['input_norm']} | {r['model']} | {r['within_pooled']:.3f} | {r['leave_one_out']:.3f} |")
    loso = result["flexgrid_loso_r2"]
    lines += ["", f"flexgrid_loso_r2 (the best donning-adapted model, leave one session out): {loso:.3f}"]
    best = max(result["label_alignment"], key=lambda r: r["rf_r2"])
    lines += [
        "",
        f"Label-to-grid alignment (random forest, within session, pooled): peak at {best['lag_frames']:+d} frames",
    ]
    lines += [
        "",
        "| label lag (frames) | " + " | ".join(f"{r['lag_frames']:+d}" for r in result["label_alignment"]) + " |",
    ]
    lines += ["|---" * (len(result["label_alignment"]) + 1) + "|"]
    lines += ["| R^2 | " + " | ".join(f"{r['rf_r2']:.3f}" for r in result["label_alignment"]) + " |"]
    md = "\n".join(lines) + "\n"
    (Path(out) / "external_check.md").write_text(md)
    return md
