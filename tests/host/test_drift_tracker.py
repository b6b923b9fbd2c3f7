"""The live drift tracker: it follows a band whose gains and levels drift while the wearer keeps moving
as in the first minute, and it does not follow a wearer who holds a fist or does something else."""

import numpy as np

from telefmg.inference.donning import DonningAdapter

RATE = 20.0
MIX = np.random.default_rng(5).normal(0, 1, (10, 28))  # how the hand presses the cells


def _activity(seconds: float, seed: int = 0) -> np.ndarray:
    """The same mix of movements throughout: ten joints, each its own slow sine."""
    t = np.arange(int(seconds * RATE)) / RATE
    return np.stack([30 + 25 * np.sin(2 * np.pi * (0.2 + 0.03 * j) * t + j + seed) for j in range(10)], 1)


def _band(angles: np.ndarray, drift: bool) -> np.ndarray:
    """The cells as the band reads them; with drift each gain grows 40 % and each level rises over the
    session (sweat, warming, creep), starting after the first minute."""
    pressure = 400 + (angles - 30) @ MIX * 4
    if not drift:
        return pressure
    t = np.arange(len(angles)) / RATE
    late = np.clip((t - 60) / (len(angles) / RATE - 60), 0, None)[:, None]
    return pressure * (1 + 0.4 * late) + 120 * late


class _Readout:
    """A model that reads the angles linearly from the standardised cells, fitted on the first minute."""

    def __init__(self, first_x: np.ndarray, first_y: np.ndarray) -> None:
        z = (first_x - first_x.mean(0)) / first_x.std(0)
        self.w, *_ = np.linalg.lstsq(np.c_[z, np.ones(len(z))], first_y, rcond=None)
        self.meta = {"grid_rows": 4, "grid_cols": 7, "adaptation": {"kind": "donning", "seconds": 60}}
        self.meta["joint_names"] = [f"j{k}" for k in range(10)]
        self.warming_up = False

    def step(self, z):
        return np.r_[z, 1.0] @ self.w

    def reset(self):
        pass


def _run(adapter: DonningAdapter, x: np.ndarray) -> np.ndarray:
    return np.array([adapter.step(f) for f in x])


def test_the_tracker_follows_a_drifting_band_while_the_wearer_moves_as_in_the_first_minute():
    y = _activity(12 * 60)
    x = _band(y, drift=True)
    n = int(60 * RATE)
    model = _Readout(x[:n], y[:n])
    fixed = _run(DonningAdapter(model, RATE), x)
    tracking = DonningAdapter(model, RATE, track_drift=True)
    tracked = _run(tracking, x)
    last = slice(-int(120 * RATE), None)
    err_fixed, err_tracked = (np.abs(p[last] - y[last]).mean() for p in (fixed, tracked))
    assert tracking.tracker is not None and tracking.tracker.updates > 60
    assert err_tracked < 0.6 * err_fixed, (err_tracked, err_fixed)
    assert "tracking drift" in tracking.state


def test_a_fist_held_for_two_minutes_or_another_task_moves_nothing():
    y = _activity(60)
    x = _band(y, drift=False)
    model = _Readout(x, y)
    for later in (np.repeat(y[np.argmax(y.sum(1))][None], int(120 * RATE), 0), 0.4 * _activity(120, seed=3) + 10):
        adapter = DonningAdapter(model, RATE, track_drift=True)
        _run(adapter, x)
        mean, std = adapter.mean.copy(), adapter.std.copy()
        out = _run(adapter, _band(later, drift=False))
        assert adapter.tracker is not None and adapter.tracker.updates == 0
        np.testing.assert_array_equal(adapter.mean, mean)
        np.testing.assert_array_equal(adapter.std, std)
        np.testing.assert_allclose(out[-1], _run(DonningAdapter(model, RATE), np.r_[x, _band(later, False)])[-1])
