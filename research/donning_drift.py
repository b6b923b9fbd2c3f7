"""Does the donning adaptation keep its gain over a long donning, as the band drifts (sweat, creep,
migration)? The new-donning models `make ladder` saved (build/ladder/emulator/models) on fresh 16-minute
donnings of the train user, scored in 4-minute spans; the rise from the first span to the last.
Usage: .venv/bin/python -m research.donning_drift [LADDER_DIR] [DONNINGS]   (build/ladder, 3)"""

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


def spans(model: TrainedModel, s: Session) -> list[float]:
    pred = model.predict(s.x, s.rate_hz)
    err = np.abs(pred - s.y).mean(1)
    n = int(SPAN_MIN * 60 * s.rate_hz)
    return [float(err[max(k * n, WARMUP) : (k + 1) * n].mean()) for k in range(int(MINUTES / SPAN_MIN))]


def main(ladder: str = "build/ladder", donnings: str = "3") -> None:
    data = Path(ladder) / "long"
    path = data / "train.h5"
    if not path.exists():
        sim_dataset(*("--out", str(data), "--user", "train", "--sessions", donnings, "--minutes", str(MINUTES)),
                    *("--seed", "900", "--jobs", "2"))  # fmt: skip
    sessions = load_recordings([path])
    out = {}
    for pt in sorted((Path(ladder) / "emulator" / "models").glob("*.pt")):
        model = TrainedModel.load(pt)
        per = np.mean([spans(model, s) for s in sessions], axis=0)
        out[pt.stem] = {"spans_deg": [round(float(v), 2) for v in per], "rise_percent": 100 * (per[-1] / per[0] - 1)}
        print(json.dumps({pt.stem: out[pt.stem]}), flush=True)
    (Path(ladder) / "donning_drift.json").write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main(*sys.argv[1:])
