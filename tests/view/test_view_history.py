"""The page's plots over time, from the view's own numbers: the pose lag and error against the glove,
and the link's history a second a point."""

import numpy as np
import pytest
from telefmg_view.history import LINK_HISTORY_S, LinkHistory, strip_tracking, tracking


def glove_and_prediction(lag_s: float, rate: float = 50.0, seconds: float = 10.0, offset: float = 0.0):
    t = np.arange(0, seconds, 1 / rate)
    phases = np.linspace(0, 2, 10)
    angles = lambda tt: 40 + 30 * np.sin(2 * np.pi * 0.4 * tt[:, None] + phases)  # noqa: E731
    return t, angles(t - lag_s) + offset, angles(t)


@pytest.mark.parametrize("lag_s", [0.0, 0.07, 0.13, -0.05])
def test_the_pose_lag_is_how_far_the_prediction_runs_behind_the_glove(lag_s):
    t, predicted, glove = glove_and_prediction(lag_s)
    got = tracking(t, predicted, glove)
    assert got["lag_ms"] == pytest.approx(1000 * lag_s, abs=3)  # refined below the 20 ms between points


def test_the_error_is_each_joints_mean_absolute_difference():
    t, predicted, glove = glove_and_prediction(0.0, offset=4.0)
    predicted[:, 3] += 6.0
    got = tracking(t, predicted, glove)
    assert got["mae"][0] == pytest.approx(4.0) and got["mae"][3] == pytest.approx(10.0)
    assert got["lag_ms"] == pytest.approx(0.0, abs=3)  # an offset is not a delay


def test_a_glove_held_still_or_no_glove_gives_no_lag():
    t, predicted, _ = glove_and_prediction(0.1)
    still = np.full_like(predicted, 30.0)
    assert tracking(t, predicted, still)["lag_ms"] is None
    assert strip_tracking([(ti, list(p), None) for ti, p in zip(t, predicted)], 10.0) == {"mae": None, "lag_ms": None}


def test_the_link_history_keeps_a_point_a_second_with_what_was_lost_in_it():
    h = LinkHistory()
    lost = 0
    for k in range(4 * LINK_HISTORY_S):  # ten minutes, sampled twice a second
        now = 1000.0 + 0.5 * k
        if k == 40:
            lost += 7  # a burst of loss at 20 s
        h.sample(now, 40.0, lost, 0, 0)
    got = h.after(-1)
    assert len(got["t"]) == LINK_HISTORY_S  # the last 5 minutes only
    assert np.allclose(np.diff(got["t"]), 1.0)
    assert sum(got["lost"]) == 0  # the loss at 20 s has scrolled out
    h2 = LinkHistory()
    h2.sample(0.0, 40, 0, 0, 0)
    h2.sample(1.0, 40, 0, 3, 1)
    h2.sample(1.5, 40, 0, 9, 1)  # within the second: no new point
    h2.sample(2.0, 0, 0, 9, 2)
    got = h2.after(-1)
    assert got["t"] == [0.0, 1.0, 2.0] and got["dropped"] == [0, 3, 6] and got["reconnects"] == [0, 1, 1]
    assert h2.after(got["last"])["t"] == []  # a page asks only for what it has not had
