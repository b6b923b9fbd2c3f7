"""Does the donning adaptation keep its gain over a long donning, as the band drifts (sweat, creep,
migration)? The new-donning models `make ladder` saved (build/ladder/emulator/models) on fresh 16-minute
donnings of the train user, scored in 4-minute spans; the rise from the first span to the last. The
same donnings are generated a second time with every slow drift off (DRIFTS), so that what the drift
costs is told apart from what the protocol's later phases cost: `drift_excess_percent` is, per span,
the error with drift over the error without.
With `live`, the adapting models instead run as a user runs them - exported to ONNX, through the
driver's make_runner, frame by frame - once with the statistics fixed after the first minute and once
tracking the drift (telefmg.inference.drift_tracker).
Usage: .venv/bin/python -m research.donning_drift [LADDER_DIR] [DONNINGS] [live]   (build/ladder, 3)"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from model_export.data import Session, load_recordings
from model_export.evaluate import WARMUP
from model_export.trained import TrainedModel

from .sim_command import sim_dataset

SPAN_MIN, MINUTES = 4.0, 16.0
# what changes within a donning as time passes (hil_sim/realism.py); everything else stays as fitted
DRIFTS = ("fsr_creep_per_decade", "skin_warming_k", "sweat_drift_sd", "migration_cm_per_hour")


def spans(model: TrainedModel, s: Session, pred: np.ndarray | None = None) -> list[float]:
    pred = model.predict(s.x, s.rate_hz) if pred is None else pred
    err = np.abs(pred - s.y).mean(1)
    n = int(SPAN_MIN * 60 * s.rate_hz)
    return [float(err[max(k * n, WARMUP) : (k + 1) * n].mean()) for k in range(int(MINUTES / SPAN_MIN))]


def donnings(folder: Path, count: str, drift: bool) -> list[Session]:
    path = folder / "train.h5"
    if not path.exists():
        off = [] if drift else [a for name in DRIFTS for a in ("--effect", f"{name}=0")]
        sim_dataset(*("--out", str(folder), "--user", "train", "--sessions", count, "--minutes", str(MINUTES)),
                    *("--seed", "900", "--jobs", "2"), *off)  # fmt: skip
    return load_recordings([path])


def live_predictions(path: Path, s: Session, track: bool) -> np.ndarray:
    """The angles as `telefmg infer` gives them: ONNX through the driver's runner, frame by frame."""
    from telefmg.inference import make_runner

    runner = make_runner(path, s.rate_hz, track_drift=track)
    return np.array([runner.step(f) for f in s.x])


def live(ladder: Path, drifting: list[Session], still: list[Session]) -> dict:
    out = {}
    for pt in sorted((ladder / "emulator" / "models").glob("*.pt")):
        model = TrainedModel.load(pt)
        if model.adaptation is None or model.adaptation["kind"] not in ("donning", "film"):
            continue
        onnx = model.export(ladder / "live-onnx", pt.stem)
        path = onnx.get("step", onnx["window"])
        for track in (False, True):
            per = np.mean([spans(model, s, live_predictions(path, s, track)) for s in drifting], axis=0)
            base = np.mean([spans(model, s, live_predictions(path, s, track)) for s in still], axis=0)
            name = f"{pt.stem} live" + (", tracking drift" if track else "")
            out[name] = {
                "spans_deg": [round(float(v), 2) for v in per],
                "rise_percent": 100 * (per[-1] / per[0] - 1),
                "spans_without_drift_deg": [round(float(v), 2) for v in base],
                "drift_excess_percent": [round(float(100 * (a / b - 1)), 1) for a, b in zip(per, base)],
            }
            print(json.dumps({name: out[name]}), flush=True)
    return out


def main(ladder: str = "build/ladder", count: str = "3", mode: str = "") -> None:
    drifting = donnings(Path(ladder) / "long", count, drift=True)
    still = donnings(Path(ladder) / "long-nodrift", count, drift=False)
    if mode == "live":
        (Path(ladder) / "donning_drift_live.json").write_text(json.dumps(live(Path(ladder), drifting, still), indent=1))
        return
    out = {}
    for pt in sorted((Path(ladder) / "emulator" / "models").glob("*.pt")):
        model = TrainedModel.load(pt)
        per = np.mean([spans(model, s) for s in drifting], axis=0)
        base = np.mean([spans(model, s) for s in still], axis=0)
        out[pt.stem] = {
            "spans_deg": [round(float(v), 2) for v in per],
            "rise_percent": 100 * (per[-1] / per[0] - 1),
            "spans_without_drift_deg": [round(float(v), 2) for v in base],
            "rise_without_drift_percent": 100 * (base[-1] / base[0] - 1),
            "drift_excess_percent": [round(float(100 * (a / b - 1)), 1) for a, b in zip(per, base)],
        }
        print(json.dumps({pt.stem: out[pt.stem]}), flush=True)
    (Path(ladder) / "donning_drift.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:])
