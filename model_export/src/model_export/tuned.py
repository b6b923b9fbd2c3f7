"""A neural model for small, noisy real data (external-check's `fcnn_tuned`), every choice made on
validation inside the training data, never on the test:
- inputs: each cell mapped through its training quantiles onto a normal, so heavy tails, drifting
  cells and cells dead in some sessions cannot dominate a layer (the trees' rank invariance, given
  to a network);
- size (two FC-NNs) and epoch count chosen by the error on validation: the last 20 % of each training
  session when the test is later in the same sessions, the last training session when it is others;
- then refit on all the training data for that many epochs, five seeds averaged (the variance of one
  small network on a few thousand frames is as large as the differences between models)."""

from __future__ import annotations

import dataclasses

import numpy as np

from .config import TrainConfig
from .data import Normalizer, Session, cut_session
from .registry import build_model, default_config
from .trained import TrainedModel

__all__ = ["fit_predict_tuned", "CANDIDATES", "SEEDS"]

CANDIDATES = ({"fc_layers": 2, "fc_hidden": 128}, {"fc_layers": 3, "fc_hidden": 256})
SEEDS = 5
VAL_SHARE = 0.2
MAX_EPOCHS, PATIENCE = 60, 8
BATCH, WEIGHT_DECAY, INPUT_NOISE = 128, 1e-2, 0.3


def _quantiles(train: list[Session]):
    from sklearn.preprocessing import QuantileTransformer

    x = np.concatenate([s.x.reshape(len(s), -1) for s in train])
    qt = QuantileTransformer(n_quantiles=min(200, len(x)), output_distribution="normal", random_state=0).fit(x)
    seen = qt.transform(x)
    lo, hi = seen.min(0), seen.max(0)  # a cell constant in training stays constant, however wild later

    def apply(s: Session) -> Session:
        z = np.clip(qt.transform(s.x.reshape(len(s), -1)), lo, hi).reshape(s.x.shape).astype(np.float32)
        return dataclasses.replace(s, x=z)

    return apply


def _validation_split(train: list[Session], test: list[Session]) -> tuple[list[Session], list[Session]]:
    if {s.name for s in test} & {s.name for s in train} or len(train) < 2:
        cuts = [cut_session(s, 1 - VAL_SHARE) for s in train]
        return [head for head, _ in cuts], [tail for _, tail in cuts]
    return train[:-1], train[-1:]


def _train(over: dict, sessions, val, norm, epochs: int, seed: int, progress: bool) -> tuple[TrainedModel, dict]:
    rows, cols = sessions[0].x.shape[1:]
    cfg = dataclasses.replace(default_config("fcnn", rows, cols, sessions[0].y.shape[1]), **over)
    model = TrainedModel(build_model(cfg, seed), cfg, norm)
    patience = PATIENCE if val else epochs + 1
    tcfg = TrainConfig(
        epochs=epochs,
        patience=patience,
        seed=seed,
        batch_windows=BATCH,
        weight_decay=WEIGHT_DECAY,
        noise_std=INPUT_NOISE,
    )
    return model, model.train(tcfg, sessions, val, progress)


def fit_predict_tuned(
    train: list[Session], test: list[Session], seed: int = 0, progress: bool = False
) -> list[np.ndarray]:
    """Predictions (frames, outputs) for each test session."""
    quantile = _quantiles(train)
    train_q, test_q = [quantile(s) for s in train], [quantile(s) for s in test]
    fit, val = _validation_split(train_q, test_q)
    norm = Normalizer.fit(fit)
    best: tuple[float, dict, int] | None = None
    for over in CANDIDATES:
        _, res = _train(over, fit, val, norm, MAX_EPOCHS, seed, progress)
        losses = [h["val_loss"] for h in res["history"]]
        epochs = int(np.argmin(losses)) + 1
        if best is None or min(losses) < best[0]:
            best = (min(losses), over, epochs)
    assert best is not None
    _, over, epochs = best
    norm = Normalizer.fit(train_q)
    preds = []
    for k in range(SEEDS):
        model, _ = _train(over, train_q, [], norm, epochs, seed + k, progress)
        preds.append([model.predict(s.x) for s in test_q])
    return [np.mean([p[i] for p in preds], axis=0) for i in range(len(test))]
