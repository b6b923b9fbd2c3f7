"""Fits the emulator's one free number, its severity, to one figure of the paper: the FC-NN's error
on the paper's protocol (train user, 15 sessions of 25,530 frames, 5 more held out, the band put on
anew each session) is 13.3 deg +- 1.5. Bisection on the severity; nothing else is tuned.

The emulator is run through its command (`telefmg sim-dataset`, from telefmg-sim), never imported:
the model tools stay a layer beside the emulator (`pip install telefmg-models[sim]`).
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from model_export.config import TrainConfig
from model_export.data import load_recordings, split_sessions
from model_export.trained import TrainedModel

from .sim_command import sim_dataset

__all__ = ["PAPER_FCNN_DEG", "PaperProtocol", "fcnn_error", "calibrate"]

PAPER_FCNN_DEG, PAPER_FCNN_TOL = 13.3, 1.5
FRAMES_PER_SESSION = 25_530


@dataclass
class PaperProtocol:
    train_sessions: int = 15
    test_sessions: int = 5
    minutes: float = FRAMES_PER_SESSION / 40 / 60
    epochs: int = 8
    max_steps: int = 400
    seed: int = 11
    jobs: int = 2


def fcnn_error(severity: float, p: PaperProtocol, workdir: Path, log=print) -> dict:
    """Records the paper's protocol at `severity`, trains the FC-NN on it, scores the held-out sessions."""
    t0 = time.perf_counter()
    out = workdir / f"severity_{severity:.4f}"
    n = p.train_sessions + p.test_sessions
    path = _record(out, n, p, severity)
    t_data = time.perf_counter() - t0
    sessions = load_recordings([path])
    train, test = split_sessions(sessions, p.test_sessions)
    train, val = train[:-1], train[-1:]
    tcfg = TrainConfig(epochs=p.epochs, max_steps_per_epoch=p.max_steps, seed=p.seed)
    err = float(TrainedModel.fit("fcnn", train, val, tcfg).errors(test).mean())
    truth = load_recordings([path], label="true_angles")[-p.test_sessions :]  # the emulator's exact angles
    labels = [float(abs(s.y - t.y).mean()) for s, t in zip(test, truth, strict=True)]
    res = {
        "severity": severity,
        "fcnn_deg": err,
        "glove_label_error_deg": sum(labels) / len(labels),
        "parameters": _strengths(path),
        "data_s": t_data,
        "total_s": time.perf_counter() - t0,
    }
    log(
        f"severity {severity:.3f}: FC-NN {err:.2f} deg (glove labels {res['glove_label_error_deg']:.2f} deg off "
        f"the truth; data {t_data:.0f} s, all {res['total_s']:.0f} s)"
    )
    return res


def _record(out: Path, sessions: int, p: PaperProtocol, severity: float) -> Path:
    sim_dataset(
        *("--out", str(out), "--user", "train", "--sessions", str(sessions), "--minutes", repr(p.minutes)),
        *("--seed", str(p.seed), "--force", "--severity", repr(severity), "--jobs", str(p.jobs)),
    )
    return out / "train.h5"


def _strengths(path: Path) -> dict:
    """The emulator's strengths behind a recording (its band_info)."""
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    f = open_recording(path)
    try:
        return load_session(f, list_sessions(f)[0])["band_info"].get("realism", {})
    finally:
        f.close()


def calibrate(p: PaperProtocol, out: Path, iterations: int = 6, log=print) -> dict:
    """Bisection on severity in [0, 1] toward PAPER_FCNN_DEG; writes the result to `out` (JSON)."""
    with tempfile.TemporaryDirectory(prefix="telefmg-sim-calibrate-") as tmp:
        work = Path(tmp)
        tried = [fcnn_error(1.0, p, work, log)]
        lo, hi = 0.0, 1.0
        if tried[-1]["fcnn_deg"] >= PAPER_FCNN_DEG:
            for _ in range(iterations):
                mid = (lo + hi) / 2
                tried.append(fcnn_error(mid, p, work, log))
                if abs(tried[-1]["fcnn_deg"] - PAPER_FCNN_DEG) < 0.25:
                    break
                lo, hi = (mid, hi) if tried[-1]["fcnn_deg"] < PAPER_FCNN_DEG else (lo, mid)
    best = min(tried, key=lambda r: abs(r["fcnn_deg"] - PAPER_FCNN_DEG))
    result = {
        "severity": best["severity"],
        "fcnn_deg": best["fcnn_deg"],
        "target_deg": PAPER_FCNN_DEG,
        "within_paper_range": abs(best["fcnn_deg"] - PAPER_FCNN_DEG) <= PAPER_FCNN_TOL,
        "glove_label_error_deg": best["glove_label_error_deg"],
        "protocol": p.__dict__,
        "tried": [{k: v for k, v in r.items() if k != "parameters"} for r in tried],
        "parameters": best["parameters"],
    }
    out.write_text(json.dumps(result, indent=1) + "\n")
    log(f"fitted severity {best['severity']:.3f}: FC-NN {best['fcnn_deg']:.2f} deg (paper {PAPER_FCNN_DEG} +- 1.5)")
    for k, v in result["parameters"].items():
        log(f"  {k}: {v:.4g}")
    return result


def main_log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _args(p) -> None:
    from model_export.cli.common import EPOCHS
    from telefmg.cli.args import whole

    p.add_argument("--out", required=True, help="JSON to write (the shipped one: hil_sim/src/hil_sim/calibration.json)")
    p.add_argument("--iterations", type=whole(1, 20, "an iteration count"), default=6, help="bisection steps")
    p.add_argument("--epochs", type=EPOCHS, default=8, help="FC-NN training epochs per try")
    p.add_argument("--jobs", type=whole(1, 64, "a job count"), default=2, help="sessions generated in parallel")


def _main(args) -> int:
    calibrate(PaperProtocol(epochs=args.epochs, jobs=args.jobs), Path(args.out), args.iterations, log=main_log)
    return 0


DESCRIPTION = (
    "Records the paper's protocol on the emulator (train user, 15 + 5 sessions of 25,530 frames), trains the "
    "FC-NN and bisects the one severity of the non-idealities toward 13.3 deg; prints the fitted parameters and "
    "writes them as JSON. Needs telefmg-sim; about a minute a try."
)

if __name__ == "__main__":
    from .command import run

    sys.exit(run("sim_calibration", DESCRIPTION, _args, _main))
