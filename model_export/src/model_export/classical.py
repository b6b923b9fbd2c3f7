"""Classical baselines beside the neural models, on the same sessions and splits: the mean, ridge
regression, a random forest and gradient boosting (scikit-learn), each mapping one frame to the
labels. Inputs are standardised with the same spread floor as the neural models' normaliser."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .data import Session, spread_floor

__all__ = ["CLASSICAL", "CLASSICAL_NAMES", "fit", "fit_predict"]

CLASSICAL = ("mean", "ridge", "rf", "gbm")
CLASSICAL_NAMES = {"mean": "mean", "ridge": "ridge", "rf": "random forest", "gbm": "gradient boosting"}
MAX_TREE_FRAMES = 60_000  # trees fit on an even subsample beyond this (neighbouring frames are near-copies)


def _frames(sessions: list[Session]) -> tuple[np.ndarray, np.ndarray]:
    x = np.concatenate([s.x.reshape(len(s), -1) for s in sessions]).astype(np.float64)
    y = np.concatenate([s.y for s in sessions]).astype(np.float64)
    return x, y


def _model(kind: str, seed: int):
    from sklearn.ensemble import HistGradientBoostingRegressor, RandomForestRegressor
    from sklearn.linear_model import Ridge
    from sklearn.multioutput import MultiOutputRegressor

    if kind == "ridge":
        return Ridge(alpha=10.0)
    if kind == "rf":
        return RandomForestRegressor(
            n_estimators=100, min_samples_leaf=5, max_features=0.33, n_jobs=-1, random_state=seed
        )
    return MultiOutputRegressor(HistGradientBoostingRegressor(max_iter=200, learning_rate=0.1, random_state=seed))


def fit(kind: str, train: list[Session], seed: int = 0) -> Callable[[list[Session]], list[np.ndarray]]:
    """The model fitted once on `train`: a function from sessions to their predictions (frames, outputs)."""
    if kind not in CLASSICAL:
        raise ValueError(f"unknown classical model {kind!r}")
    x, y = _frames(train)
    if kind == "mean":
        mean = y.mean(0)
        return lambda test: [np.tile(mean, (len(s), 1)) for s in test]
    mu, sd = x.mean(0), spread_floor(x.std(0))
    if kind in ("rf", "gbm") and len(x) > MAX_TREE_FRAMES:
        keep = np.linspace(0, len(x) - 1, MAX_TREE_FRAMES).astype(int)
        x, y = x[keep], y[keep]
    model = _model(kind, seed).fit((x - mu) / sd, y)
    return lambda test: [
        np.asarray(model.predict((s.x.reshape(len(s), -1) - mu) / sd)).reshape(len(s), -1) for s in test
    ]


def fit_predict(kind: str, train: list[Session], test: list[Session], seed: int = 0) -> list[np.ndarray]:
    """Predictions (frames, outputs) for each test session."""
    return fit(kind, train, seed)(test)
