"""The demo models `make model` trains, plain and with each donning adaptation (the same data and
recipe: 14 protocol and 3 task sessions of the train user, one validation session, 15 epochs of full
passes, no augmentation), side by side: the validation donning (in each model's JSON report), new
donnings of the train user (the last 30 % of `make ladder`'s 5 test donnings, never trained on), the
oracle for them (the plain recipe also trained on their labelled first 70 %), and unseen users live
(ONNX through the driver's runner, frame by frame, scored after the first minute), 16-minute donnings
in 4-minute spans with and without the slow drifts (donning_drift.py's); the shipped_*
figures into bench/results.json for the adaptation the validation donning chooses. Table III for each
model: `telefmg table3 --model DIR/NAME.pt`.
Usage: .venv/bin/python -m research.shipped_models [WORK]   (build; reads WORK/model-data, WORK/ladder/data
and WORK/demo-variants/tcn_{donning,coral,film}.pt from `python -m model_export.demo_model --adapt ...`)"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

import model_export.demo_recipe as recipe
from model_export.config import TrainConfig
from model_export.data import Session, cut_session, load_recordings
from model_export.registry import shipped_checkpoint
from model_export.trained import TrainedModel
from telefmg.inference.adaptations import ADAPTATIONS

from .donning_drift import donnings, live_predictions, spans
from .sim_command import sim_dataset

UNSEEN = [f"pop{u}" for u in range(105, 110)]  # 5-minute donnings, seed 700
# the adaptations a streaming model runs live with (telefmg.inference.adaptations), as make model trains them
ADAPTED = tuple(a.name for a in ADAPTATIONS.values() if a.live is not None)


def last_30(predictions: np.ndarray, s: Session) -> float:
    k = int(0.7 * len(s))
    return float(np.abs(predictions[k:] - s.y[k:]).mean())


def live_after_first_minute(onnx: Path, s: Session) -> float:
    pred = live_predictions(onnx, s, track=False)
    return float(np.abs(pred - s.y)[int(60 * s.rate_hz) :].mean())


def oracle(work: Path, test: list[Session]) -> list[float]:
    train, val = recipe.split(load_recordings(recipe.recordings(work / "model-data")))
    seen = train + [cut_session(s, 0.7)[0] for s in test]
    model = TrainedModel.new(recipe.ARCH, seen, seed=recipe.SEED)
    model.train(TrainConfig(epochs=recipe.EPOCHS, seed=recipe.SEED), seen, val)
    return [last_30(model.predict(s.x, s.rate_hz), s) for s in test]


def main(work: Path) -> dict:
    test = load_recordings([work / "ladder/data/train.h5"])[-5:]
    unseen = []
    for user in UNSEEN:
        folder = work / "shipped-models" / user
        if not (folder / f"{user}.h5").exists():
            sim_dataset("--out", str(folder), "--user", user, "--sessions", "1", "--minutes", "5", "--seed", "700")
        unseen += load_recordings([folder / f"{user}.h5"])
    variants = work / "demo-variants"
    drifting = donnings(work / "ladder" / "long", "3", drift=True)  # 16 minutes in 4-minute spans
    still = donnings(work / "ladder" / "long-nodrift", "3", drift=False)
    out: dict = {}
    validation = {a: json.loads((variants / f"tcn_{a}.json").read_text())["validation_error_deg"] for a in ADAPTED}
    out["chosen"] = min(validation, key=lambda a: validation[a])
    for name in ("plain", *ADAPTED):
        pt = shipped_checkpoint() if name == "plain" else variants / f"tcn_{name}.pt"
        model = TrainedModel.load(pt)
        onnx = model.export(work / "shipped-models" / "onnx", f"tcn_{name}")["step"]
        out[name] = {
            "new_donnings_deg": [last_30(model.predict(s.x, s.rate_hz), s) for s in test],
            "unseen_users_live_deg": [live_after_first_minute(onnx, s) for s in unseen],
            "long_donning_spans_deg": np.mean([spans(model, s) for s in drifting], 0).tolist(),
            "long_donning_spans_without_drift_deg": np.mean([spans(model, s) for s in still], 0).tolist(),
        }
        print(name, {k: np.round(v, 2).tolist() for k, v in out[name].items()}, flush=True)
    out["oracle"] = {"new_donnings_deg": oracle(work, test)}
    print("oracle", round(float(np.mean(out["oracle"]["new_donnings_deg"])), 2), flush=True)
    (work / "shipped-models" / "shipped_models.json").write_text(json.dumps(out, indent=1))
    return out


def figures(out: dict) -> dict:
    """The donning targets at the shipped models' training, the adaptation the validation donning
    chooses (the lowest validation error in the models' reports) against the plain model."""
    mean = {k: float(np.mean(v["new_donnings_deg"])) for k, v in out.items() if k != "chosen"}
    chosen = out["chosen"]
    plain, best, ceiling = mean["plain"], mean[chosen], mean["oracle"]
    live = {k: float(np.mean(out[k]["unseen_users_live_deg"])) for k in ("plain", chosen)}
    return {
        "shipped_donning_oracle_gap_percent": round(100 * (plain - ceiling) / plain, 1),
        "shipped_donning_gap_closed_percent": round(100 * (plain - best) / (plain - ceiling), 1),
        "shipped_donning_adapt_cut_percent": round(100 * (plain - best) / plain, 1),
        "shipped_unseen_users_live_cut_percent": round(100 * (live["plain"] - live[chosen]) / live["plain"], 1),
    }


if __name__ == "__main__":
    from telefmg.figures import merge_figures

    found = figures(main(Path(sys.argv[1] if len(sys.argv) > 1 else "build")))
    for name, value in found.items():
        print(f"{name}: {value} %")
    merge_figures("bench/results.json", found)
