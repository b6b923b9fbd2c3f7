import numpy as np
import pytest

from teleop.retarget import load_hand, retarget
from teleop.safety import SafetyConfig, SafetyFilter
from teleop.smoothing import OneEuro

FIST = np.array([50, 85, 88, 88, 88, 60, 95, 98, 98, 98.0])


@pytest.fixture
def hand():
    return load_hand("allegro")


def test_stale_data_holds_the_last_pose_then_eases_to_open(hand):
    f = SafetyFilter(hand, SafetyConfig(stale_s=0.1, ease_after_s=0.3, ease_s=1.0, max_velocity_rad_s=100))
    fist = retarget(FIST, hand)
    for k in range(10):
        q = f.update(k * 0.025, fist)
    assert np.allclose(q, fist)
    q_hold = f.update(0.225 + 0.2, None)  # 0.2 s without data: hold
    assert f.state == "hold" and np.allclose(q_hold, fist)
    q_mid = f.update(0.225 + 0.8, None)  # easing
    assert f.state == "easing"
    assert np.abs(q_mid - hand.open_pose()).sum() < np.abs(fist - hand.open_pose()).sum()
    for t in np.arange(1.1, 3.0, 0.05):
        q = f.update(0.225 + t, None)
    assert f.state == "open" and np.allclose(q, hand.open_pose())


def test_joint_velocity_is_limited(hand):
    f = SafetyFilter(hand, SafetyConfig(max_velocity_rad_s=2.0))
    f.update(0.0, retarget(np.zeros(10), hand))
    q = f.update(0.01, retarget(FIST, hand))
    assert np.abs(q - retarget(np.zeros(10), hand)).max() <= 2.0 * 0.01 + 1e-9


def test_commands_are_clamped_to_limits(hand):
    f = SafetyFilter(hand)
    q = f.update(0.0, np.full(len(hand.joint_names), 10.0))
    assert (q <= hand.upper).all()


def test_fresh_data_after_staleness_resumes_tracking(hand):
    f = SafetyFilter(hand, SafetyConfig(stale_s=0.05, ease_after_s=0.1, ease_s=0.2, max_velocity_rad_s=1000))
    f.update(0.0, retarget(FIST, hand))
    f.update(1.0, None)
    q = f.update(1.01, retarget(FIST, hand))
    assert f.state == "live" and np.allclose(q, retarget(FIST, hand))


def test_one_euro_smooths_noise_but_follows_steps():
    rng = np.random.default_rng(0)
    f = OneEuro(min_cutoff=1.0, beta=0.05)
    noisy = [f(k / 100, np.array([10.0]) + rng.normal(0, 2, 1)) for k in range(200)]
    assert np.std(noisy[100:]) < 1.0
    stepped = [f(2 + k / 100, np.array([60.0])) for k in range(100)]
    assert abs(stepped[-1][0] - 60) < 2
