"""Real-data import (OpenMuscle FlexGrid CSVs, the traps its README lists), the normaliser's
spread floor, and the classical baselines every comparison carries."""

import csv
from pathlib import Path

import numpy as np
import pytest

from model_export.classical import fit_predict
from model_export.data import Normalizer, Session
from model_export.external import Skipped, load_flexgrid_csv, load_flexgrid_dir
from model_export.external_check import r2_score


def _write(path, grid, labels, *, rows_without_labels=0):
    """A FlexGrid CSV: grid (T, 4, 16) counts, labels (T, 4); some extra rows with empty labels."""
    t_n = len(grid)
    header = ["timestamp"] + [f"R{r}C{c}" for r in range(4) for c in range(16)] + [f"label_{k}" for k in range(4)]
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for i in range(t_n):
            w.writerow([f"{i / 9:.3f}", *grid[i].reshape(-1).astype(int), *labels[i]])
        for i in range(rows_without_labels):
            w.writerow([f"{(t_n + i) / 9:.3f}", *grid[i].reshape(-1).astype(int), "", "", "", ""])
    return path


def _session(rng, t_n=300):
    flex = (np.sin(np.linspace(0, 12, t_n)) + 1) / 2  # 0 open .. 1 fist
    grid = 500 + 800 * flex[:, None, None] * rng.uniform(0.5, 1.5, (1, 4, 16)) + rng.normal(0, 5, (t_n, 4, 16))
    return grid, flex


def test_importer_keeps_fists_drops_unlabelled_rows_and_turns_0_1_labels(tmp_path):
    rng = np.random.default_rng(0)
    grid, flex = _session(rng)
    labels = np.tile(1.0 - flex[:, None], (1, 4))  # 0..1 units: rest 1.0, a fist 0.0
    labels[flex > 0.97] = 0.0  # full fists: every label zero, a real pose
    s = load_flexgrid_csv(_write(tmp_path / "s.csv", grid, labels, rows_without_labels=40))
    assert isinstance(s, Session)
    assert len(s) == len(grid)  # the fists stay, the 40 rows with no labeller packet go
    # turned so that more means more flexed: labels rise with the grid's pressure
    assert np.corrcoef(s.y[:, 0], s.x.reshape(len(s), -1).mean(1))[0, 1] > 0.9


@pytest.mark.parametrize(
    "trap, reason",
    [("still", "labels never move"), ("blank", "blank grid"), ("one_row", "one row"), ("short", "under 50")],
)
def test_importer_skips_sessions_that_cannot_teach_or_test(tmp_path, trap, reason):
    rng = np.random.default_rng(1)
    grid, flex = _session(rng)
    labels = np.tile(1000 + 900 * flex[:, None], (1, 4))  # raw labeller counts
    if trap == "still":
        labels = 1500 + rng.normal(0, 1.5, labels.shape)
    elif trap == "blank":
        grid[:] = 0
        grid[:, 0, :2] = 300
    elif trap == "one_row":
        grid[:, 1:, :] = 0
    elif trap == "short":
        grid, labels = grid[:30], labels[:30]
    s = load_flexgrid_csv(_write(tmp_path / f"{trap}.csv", grid, labels))
    assert isinstance(s, Skipped) and reason in s.reason
    skipped: list = []
    _write(tmp_path / "good.csv", *_session(rng)[:1], np.tile(1000 + 900 * flex[:, None], (1, 4)))
    assert [x.name for x in load_flexgrid_dir(tmp_path, skipped)] == ["good"]
    assert [x.name for x in skipped] == [trap]


def test_a_cell_dead_in_training_cannot_blow_up_at_test_time():
    rng = np.random.default_rng(2)
    x = rng.normal(0, 50, (500, 4, 7)).astype(np.float32)
    x[:, 0, 0] = 0.0  # dead in every training session
    norm = Normalizer.fit([Session("a", "u", x, rng.normal(0, 1, (500, 10)).astype(np.float32))])
    live = np.zeros((1, 4, 7), np.float32)
    live[0, 0, 0] = 400.0  # the cell wakes up later
    assert np.abs(norm.x(live)).max() < 100  # was 400 / 1e-3 = 400,000


def test_classical_baselines_beat_the_mean_where_the_signal_is():
    rng = np.random.default_rng(3)

    def sessions(n):
        x = rng.normal(0, 1, (n, 4, 7)).astype(np.float32)
        y = np.stack([np.sin(2 * x[:, 0, 0]) + 0.5 * x[:, 1, 3], x[:, 2, 2] * (x[:, 3, 5] > 0)], 1)
        return [Session("s", "u", x, (y + rng.normal(0, 0.1, y.shape)).astype(np.float32))]

    train, test = sessions(4000), sessions(1000)
    y = test[0].y
    scores = {k: r2_score(y, fit_predict(k, train, test)[0]) for k in ("mean", "ridge", "rf", "gbm")}
    assert abs(scores["mean"]) < 0.02
    assert scores["ridge"] > 0.1  # the linear part
    assert scores["rf"] > scores["ridge"] + 0.2 and scores["gbm"] > scores["ridge"] + 0.2  # the rest


def test_the_three_per_session_input_normalisations(tmp_path):
    rng = np.random.default_rng(4)
    grid, flex = _session(rng)
    path = _write(tmp_path / "s.csv", grid, np.tile(1000 + 900 * flex[:, None], (1, 4)))
    raw = load_flexgrid_csv(path, "none")
    base = load_flexgrid_csv(path, "baseline")
    std = load_flexgrid_csv(path, "standardise")
    assert np.array_equal(raw.x, grid.astype(int))  # counts as recorded
    offset = raw.x - base.x  # one baseline per cell, the same all session
    assert np.allclose(offset, offset[:1]) and np.abs(offset).max() > 100
    flat = std.x.reshape(len(std), -1)
    assert np.allclose(flat.mean(0), 0, atol=1e-3) and np.allclose(flat.std(0), 1, atol=1e-2)
    with pytest.raises(ValueError, match="input_norm"):
        load_flexgrid_csv(path, "zscore")


def test_the_validated_network_learns_a_nonlinear_map_and_shrugs_off_a_wild_cell(monkeypatch):
    """tuned.py on a nonlinear map where one cell is dead in training and wild at test time: its
    quantile inputs keep that cell bounded, and its choices come from validation, not the test."""
    from model_export import tuned
    from model_export.tuned import fit_predict_tuned

    monkeypatch.setattr(tuned, "SEEDS", 2)  # the averaging is not what this checks

    rng = np.random.default_rng(4)

    def session(name, n, wild=False):
        x = rng.normal(0, 1, (n, 4, 7)).astype(np.float32)
        y = np.stack([np.sin(2 * x[:, 0, 0]) + 0.5 * x[:, 1, 3], x[:, 2, 2] * (x[:, 3, 5] > 0)], 1)
        x[:, 3, 6] = rng.normal(0, 1e4, n) if wild else 0.0
        return Session(name, "u", x, (y + rng.normal(0, 0.1, y.shape)).astype(np.float32), 9.0)

    train, test = [session("a", 800), session("b", 800)], [session("c", 400, wild=True)]
    p = fit_predict_tuned(train, test)[0]
    assert p.shape == test[0].y.shape and np.isfinite(p).all()
    assert r2_score(test[0].y, p) > 0.5


def test_the_shipped_flexgrid_sessions_load_from_a_clone_alone_with_their_licence():
    from model_export.external import load_flexgrid_dir

    shipped = Path(__file__).resolve().parents[2] / "datasets" / "flexgrid"
    assert "MIT License" in (shipped / "LICENSE").read_text()
    skipped: list = []
    sessions = load_flexgrid_dir(shipped, skipped)
    assert len(sessions) + len(skipped) == 12
    assert len(sessions) >= 5 and all(s.x.shape[1:] == (4, 16) for s in sessions)
    first = load_flexgrid_dir(shipped, input_norm="first_minute")
    for s in first:  # standardised by its first minute: mean ~0 there
        n = int(round(60 * s.rate_hz))
        assert np.abs(s.x[:n].reshape(min(n, len(s)), -1).mean(0)).max() < 1e-3


def test_the_random_frame_row_holds_out_a_share_of_every_session():
    from model_export.external_check import _random_frames, flexgrid_loso_r2

    x, y = np.zeros((1000, 4, 16), np.float32), np.zeros((1000, 4), np.float32)
    sessions = [Session(f"s{k}", "u", x, y, 9.0) for k in range(3)]
    train, test = _random_frames(sessions, seed=0)
    for a, b in zip(train, test):
        assert len(a) + len(b) == 1000 and 250 < len(b) < 350
    rows = [{"input_norm": "first_minute", "leave_one_out": 0.07}, {"input_norm": "baseline", "leave_one_out": 0.2}]
    assert flexgrid_loso_r2({"input_normalisation": rows}) == 0.07
    loso = [{"model": "fcnn+coral", "r2": 0.09}, {"model": "rf", "r2": 0.3}]  # a plain model is not adapted
    assert flexgrid_loso_r2({"input_normalisation": rows, "splits": {"leave one session out": loso}}) == 0.09
