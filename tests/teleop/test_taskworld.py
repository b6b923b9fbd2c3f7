"""Grasp physics for Table III on the real Allegro Hand v3 model: the nominal grasp lifts and holds every
object for 2 s, 20 times in 20 with small jitter; a hand that never closes lifts none; a grasp that
opens mid-hold drops the object."""

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("scipy")

from telefmg.hand.poses import GRASPS, REST_POSE  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.retarget import load_hand, retarget  # noqa: E402 (imported after the importorskip/sys.path line above)
from teleop.taskworld import GRASP_OBJECTS, GraspWorld  # noqa: E402 (imported after the importorskip/sys.path line above)

HAND = load_hand("allegro")
T = np.arange(-0.2, 4.8, 0.025)
DESCEND, RELEASE = (0.1, 0.9), 2.2


def _min_jerk(a, b, s):
    s = np.clip(s, 0.0, 1.0)[:, None]
    w = 10 * s**3 - 15 * s**4 + 6 * s**5
    return a * (1 - w) + b * w


def _grasp_trajectory(goal_deg, open_again_at=None):
    rest, opened, goal = (retarget(a, HAND) for a in (REST_POSE, np.zeros(10), goal_deg))
    q = np.where((T < 0.5)[:, None], _min_jerk(rest, opened, T / 0.5), _min_jerk(opened, goal, (T - 1.0) / 0.8))
    if open_again_at is not None:
        q = np.where((T >= open_again_at)[:, None], _min_jerk(goal, opened, (T - open_again_at) / 0.3), q)
    return q


@pytest.fixture(scope="module")
def worlds():
    return {name: GraspWorld(HAND, name, retarget(GRASPS[name][0], HAND)) for name in GRASP_OBJECTS}


@pytest.mark.parametrize("task", list(GRASPS))
def test_the_nominal_grasp_holds_the_object_against_gravity(worlds, task):
    res = worlds[task].attempt(T, _grasp_trajectory(GRASPS[task][0]), DESCEND, RELEASE)
    assert res["held"], res


@pytest.mark.parametrize("task", list(GRASPS))
def test_the_exact_angles_hold_every_object_in_20_of_20_attempts_with_small_jitter(worlds, task):
    """The harness's ceiling on the real hand: the user's own angles, varied 1 deg (s.d.) per joint
    per attempt, grip and lift the object every time."""
    rng = np.random.default_rng(11)
    held = [
        worlds[task].attempt(T, _grasp_trajectory(GRASPS[task][0] + rng.normal(0, 1.0, 10)), DESCEND, RELEASE)["held"]
        for _ in range(20)
    ]
    assert sum(held) == 20, held


@pytest.mark.parametrize("task", list(GRASPS))
def test_a_hand_that_stays_at_rest_lifts_nothing(worlds, task):
    rest = np.repeat(retarget(REST_POSE, HAND)[None], len(T), 0)
    res = worlds[task].attempt(T, rest, DESCEND, RELEASE)
    assert not res["held"] and res["drift_m"] > 0.05


def test_opening_the_hand_during_the_hold_drops_the_ball(worlds):
    res = worlds["ball"].attempt(T, _grasp_trajectory(GRASPS["ball"][0], open_again_at=3.5), DESCEND, RELEASE)
    assert not res["held"]


def test_tracking_follows_the_commands():
    world = GraspWorld(HAND, None)
    goal = retarget(GRASPS["pole"][0], HAND)
    joints = world.track(T, np.repeat(goal[None], len(T), 0))
    assert np.abs(joints[-1] - goal).max() < 0.05
