"""`make model`: regenerate the shipped demo model from emulator data (train user).

Emulator sessions (the paper's protocol plus gestures and grasps) -> TCN -> ONNX window and step
models in host/telefmg/assets/ (each under 5 MB), the checkpoint (tcn_demo.pt, fine-tuned by Table III)
and a JSON report beside them."""
from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

from hil_sim.dataset import generate_dataset

from .config import TrainConfig
from .data import Normalizer, data_hash, load_recordings
from .evaluate import angle_errors
from .export import export_onnx
from .registry import build_model, default_config, save_checkpoint
from .train import train_model

ASSETS = Path(__file__).resolve().parents[2] / "host" / "telefmg" / "assets"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sessions", type=int, default=6)
    ap.add_argument("--minutes", type=float, default=5.0)
    ap.add_argument("--epochs", type=int, default=15)
    ap.add_argument("--out", default=str(ASSETS))
    args = ap.parse_args(argv)
    t0 = time.time()
    tmp = Path(tempfile.mkdtemp(prefix="telefmg-model-"))
    try:
        proto = generate_dataset(tmp / "protocol", "train", args.sessions, args.minutes, seed=100)
        tasks = generate_dataset(tmp / "tasks", "train", max(2, args.sessions // 3), args.minutes, scenario="tasks", seed=200)
        sessions = load_recordings([proto, tasks])
        val = [sessions[args.sessions - 1]]
        train = [s for i, s in enumerate(sessions) if i != args.sessions - 1]
        norm = Normalizer.fit(train)
        cfg = default_config("tcn")
        model = build_model(cfg, 0)
        res = train_model(model, cfg, TrainConfig(epochs=args.epochs, seed=0), train, val, norm, progress=True)
        val_err = float(angle_errors(model, cfg, val, norm).mean())
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        # the checkpoint ships too: Table III fine-tunes it for each new user
        save_checkpoint(out / "tcn_demo.pt", model, cfg, norm.as_dict(),
                        {"rate_hz": 40.0, "train_frames": sum(len(s) for s in train), "data_hash": data_hash(train)})
        paths = export_onnx(model, cfg, norm.as_dict(), out, 40.0, data_hash(train), "tcn_demo",
                            {"trained_on": "hil_sim train user, protocol + tasks scenarios"})
        report = {"validation_error_deg": val_err, "epochs": len(res["history"]), "train_sessions": len(train),
                  "train_frames": sum(len(s) for s in train), "seconds": time.time() - t0,
                  "files": {k: str(v.relative_to(out.parent.parent.parent)) if out == ASSETS else str(v)
                            for k, v in paths.items()},
                  "sizes_bytes": {k: v.stat().st_size for k, v in paths.items()}}
        (out / "tcn_demo.json").write_text(json.dumps(report, indent=1) + "\n")
        print(json.dumps(report))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
