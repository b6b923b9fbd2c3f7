"""The gesture-aware output: a held, recognised pose is sent as the named pose; anything else goes
through as predicted; entering and leaving blend, with hysteresis at the edge."""

import numpy as np
import pytest

from telefmg.hand.poses import GESTURES, GRASPS, REST_POSE
from teleop.pose_snap import PoseSnapper, SnapConfig, named_poses, snap_sequence

RATE = 40.0
T = np.arange(0, 3.0, 1 / RATE)


def _held(angles, n=None):
    return np.repeat(np.asarray(angles, float)[None], len(T) if n is None else n, 0)


def test_a_pose_far_from_every_named_pose_goes_through_as_predicted():
    wild = np.array([70, 10, 60, 5, 40, 80, 20, 90, 0, 50], float)
    out = snap_sequence(T, _held(wild))
    np.testing.assert_array_equal(out, _held(wild))


def test_a_held_near_pose_is_sent_as_the_named_pose_once_the_dwell_and_blend_have_passed():
    cfg = SnapConfig()
    target = GESTURES["index_point"][0]
    near = target + np.array([6, -5, 8, -7, 5, -6, 4, -8, 6, -3], float)  # 5.8 deg mean off
    out = snap_sequence(T, _held(near), cfg)
    settled = T >= cfg.dwell_s + cfg.blend_s + 2 / RATE
    np.testing.assert_allclose(out[settled], _held(target, int(settled.sum())), atol=1e-9)
    assert np.allclose(out[0], near)  # not before the dwell


def test_two_poses_equally_near_are_never_snapped_to():
    a, b = GESTURES["close_hand"][0], GESTURES["thumbs_up"][0]
    between = (a + b) / 2  # as near one as the other: no margin
    out = snap_sequence(T, _held(between))
    np.testing.assert_array_equal(out, _held(between))


def test_hysteresis_holds_the_pose_between_enter_and_exit_and_leaves_past_exit():
    cfg = SnapConfig(blend_s=0.0)
    target = GRASPS["pole"][0]
    snapper = PoseSnapper(cfg)
    direction = np.sign(np.arange(10) % 2 - 0.5)  # away from every other pose alike
    t = 0.0
    for _ in range(20):
        snapper.update(t, target)
        t += 1 / RATE
    assert snapper.current == "pole"
    drifted = target + direction * (cfg.enter_deg + cfg.exit_deg) / 2  # past enter, inside exit
    np.testing.assert_allclose(snapper.update(t, drifted), target)
    gone = target + direction * (cfg.exit_deg + 5)
    np.testing.assert_allclose(snapper.update(t + 1 / RATE, gone), gone)
    assert snapper.current is None


def test_the_output_never_jumps_more_than_one_blend_step_allows():
    """On a smooth prediction (poses joined by 0.5 s ramps) the share of the named pose moves at most
    dt / blend_s a frame, so the output moves at most the prediction's own step plus that share of
    the gap between prediction and pose."""
    cfg = SnapConfig()
    rng = np.random.default_rng(3)
    keys = [GESTURES["v_sign"][0] + 4, REST_POSE, GRASPS["ball"][0] - 3, GESTURES["close_hand"][0]]
    seq = []
    for a, b in zip(keys, keys[1:] + keys[:1]):
        seq += [a] * 60 + [a + (b - a) * s for s in np.linspace(0, 1, 20)]
    seq = np.asarray(seq) + rng.normal(0, 0.3, (len(seq), 10))
    t = np.arange(len(seq)) / RATE
    snapper = PoseSnapper(cfg)
    out, weights = [], []
    for ti, a in zip(t, seq):
        out.append(snapper.update(float(ti), a))
        weights.append(snapper.weight)
    out = np.asarray(out)
    assert max(weights) == 1.0 and min(weights) == 0.0  # it did snap, and let go
    step = 1 / (cfg.blend_s * RATE)
    assert np.abs(np.diff(weights)).max() <= step + 1e-9
    gap = max(np.abs(p - seq).max() for p in named_poses().values())
    assert np.abs(np.diff(out, axis=0)).max() <= np.abs(np.diff(seq, axis=0)).max() + step * gap + 1e-9


@pytest.mark.parametrize("bad", [dict(enter_deg=30, exit_deg=20), dict(dwell_s=-1), dict(poses="grips")])
def test_a_config_that_cannot_work_is_refused_with_its_reason(bad):
    from telefmg.errors import TeleFMGError

    with pytest.raises(TeleFMGError, match="snap"):
        PoseSnapper(SnapConfig(**bad))


def test_teleop_sends_the_snapped_pose_to_the_sink_once_a_gesture_is_held():
    from types import SimpleNamespace

    from telefmg.driver import WARMUP_FRAMES
    from teleop.pipeline import Pipeline
    from teleop.retarget import load_hand

    class Sink:
        def __init__(self):
            self.sent = []

        def send(self, q, seq, state, angles_deg, stamp):
            self.sent.append((q, angles_deg))

    sink, hand = Sink(), load_hand("allegro")
    pipe = Pipeline(None, None, hand, sink, snapper=PoseSnapper(), keep_log=False)
    frame = pipe.on_device_frame()
    target = GESTURES["thumbs_up"][0]
    n = WARMUP_FRAMES + 80
    frames = SimpleNamespace(
        angles=_held(target + 3.0, n),
        t_host=np.arange(n) / RATE,
        seq=np.arange(n),
        t_device_us=np.arange(n) * 25000,
    )
    for i in range(n):
        frame(frames, i)
    _, last_angles = sink.sent[-1]
    np.testing.assert_allclose(last_angles, target)  # the named pose, not the prediction 3 deg off
    assert sink.sent[WARMUP_FRAMES - 1][1] is None  # the warm-up still sends no pose
