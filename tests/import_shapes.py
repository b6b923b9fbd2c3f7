"""Small files in the shapes of real FMG data sets, for `telefmg import`'s tests: each returns what it
wrote (per session: the rows' sensor values and labels) so a test can check every row that comes out.
- grid60: a 6x10 pressure grid at 9 Hz with five finger-press forces (N); one CSV per user, trials
  marked by a column, time in ms;
- shoulder32: a 32-sensor shoulder band at about 80 Hz with elbow and wrist positions in metres;
  sessions in files, users in folders;
- band12: a 12-sensor band at 25 Hz with 4 analog labels, as .npz files without a clock."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np


def _signals(rng, n: int, k: int, rate: float) -> np.ndarray:
    """k smooth latent motions, n frames at rate Hz."""
    t = np.arange(n) / rate
    f = rng.uniform(0.1, 0.5, k)
    return np.sin(2 * np.pi * f[None] * t[:, None] + rng.uniform(0, 6, k)[None])


def _mix(rng, latent: np.ndarray, w: np.ndarray, base: float, gain: float, noise: float) -> np.ndarray:
    """Sensors as one person's fixed mix of the motions (w: motions x sensors), plus noise."""
    return base + gain * (latent @ w) + rng.normal(0, noise, (len(latent), w.shape[1]))


def write_csv(path: Path, header: list[str], rows) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    return path


def grid60(root: Path, users=("p1", "p2"), trials=4, n=240, seed=0) -> dict:
    rng = np.random.default_rng(seed)
    cells = [f"cell{i}" for i in range(60)]
    labels = [f"press_{f}" for f in ("thumb", "index", "middle", "ring", "little")]
    wrote = {}
    for user in users:
        rows = []
        t_ms = 0.0
        w = rng.uniform(0, 1, (5, 60))
        for trial in range(trials):
            latent = _signals(rng, n, 5, 9.0)
            x = np.round(_mix(rng, latent, w, 800, 300, 8)).astype(int)
            y = np.round(np.clip(2.5 + 2.5 * latent, 0, None), 3)
            for i in range(n):
                rows.append([f"{t_ms:.1f}", trial, *x[i], *y[i]])
                t_ms += 1000 / 9
            wrote[(user, f"trial={trial}")] = (x.astype(np.float32), y.astype(np.float32))
        write_csv(root / f"{user}.csv", ["time_ms", "trial", *cells, *labels], rows)
    return {"sensors": cells, "labels": labels, "sessions": wrote}


def shoulder32(root: Path, users=("u1", "u2"), sessions=4, n=400, seed=1) -> dict:
    rng = np.random.default_rng(seed)
    sensors = [f"fsr{i}" for i in range(1, 33)]
    labels = [f"{j}_{a}" for j in ("elbow", "wrist") for a in "xyz"]
    wrote = {}
    for user in users:
        w = rng.uniform(0, 1, (3, 32))
        for k in range(sessions):
            latent = _signals(rng, n, 3, 80.0)
            x = np.round(_mix(rng, latent, w, 1500, 400, 10)).astype(int)
            y = np.round(np.concatenate([0.25 + 0.1 * latent, 0.5 + 0.2 * latent], 1), 4)
            t = 100.0 + np.arange(n) / 80.0 + rng.normal(0, 0.0005, n)  # a little jitter, one rate
            rows = [[f"{t[i]:.5f}", *x[i], *y[i]] for i in range(n)]
            write_csv(root / user / f"session{k}.csv", ["t", *sensors, *labels], rows)
            wrote[(user, f"session{k}")] = (x.astype(np.float32), y.astype(np.float32))
    return {"sensors": sensors, "labels": labels, "sessions": wrote}


def band12(root: Path, sessions=4, n=500, seed=2) -> dict:
    rng = np.random.default_rng(seed)
    root.mkdir(parents=True, exist_ok=True)
    wrote = {}
    w = rng.uniform(0, 1, (4, 12))
    for k in range(sessions):
        latent = _signals(rng, n, 4, 25.0)
        x = _mix(rng, latent, w, 0.8, 0.3, 0.01).astype(np.float32)  # volts
        y = (0.5 * latent).astype(np.float32)
        np.savez(root / f"rec{k}.npz", fmg=x, labels=y)
        wrote[("lab", f"rec{k}")] = (x, y)
    return {"sessions": wrote}
