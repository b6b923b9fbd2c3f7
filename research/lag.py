"""Pose lag: how far the predicted angles trail the true ones, from the peak of their cross-correlation."""

from __future__ import annotations

import numpy as np

__all__ = ["pose_lag_ms"]


def pose_lag_ms(pred: np.ndarray, truth: np.ndarray, rate_hz: float, max_lag_s: float = 0.5) -> float:
    """Median over joints of the delay (ms, > 0: the prediction is late) that best lines the predicted
    angles (T, J) up with the true ones, by normalised cross-correlation over lags up to max_lag_s,
    refined to a fraction of a frame by a parabola through the peak; joints that hardly move are left
    out."""
    if pred.shape != truth.shape or pred.ndim != 2:
        raise ValueError(f"pred {pred.shape} and truth {truth.shape} must both be (frames, joints)")
    max_lag = int(max_lag_s * rate_hz)
    lags = np.arange(-max_lag, max_lag + 1)
    out = []
    for j in range(truth.shape[1]):
        t, p = truth[:, j] - truth[:, j].mean(), pred[:, j] - pred[:, j].mean()
        if t.std() < 1.0:  # deg: a joint that hardly moves has no lag to measure
            continue
        n = len(t)
        corr = np.array(
            [np.dot(t[: n - k], p[k:]) if k >= 0 else np.dot(t[-k:], p[: n + k]) for k in lags], dtype=float
        )
        i = int(np.argmax(corr))
        shift = float(lags[i])
        if 0 < i < len(lags) - 1:  # sub-frame peak
            a, b, c = corr[i - 1], corr[i], corr[i + 1]
            denom = a - 2 * b + c
            if denom < 0:
                shift += 0.5 * (a - c) / denom
        out.append(shift / rate_hz * 1e3)
    if not out:
        raise ValueError("no joint moves enough to measure a lag")
    return float(np.median(out))
