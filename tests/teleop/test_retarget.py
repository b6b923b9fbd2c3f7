import numpy as np
import pytest

from telefmg.errors import TeleFMGError
from telefmg.hand.joints import JOINT_NAMES
from teleop.retarget import load_hand, retarget


def angles(**deg):
    a = np.zeros(10)
    for k, v in deg.items():
        a[JOINT_NAMES.index(k)] = v
    return a


def test_allegro_drops_the_little_finger_and_has_16_joints():
    hand = load_hand("allegro")
    assert len(hand.joint_names) == 16
    q_open = retarget(np.zeros(10), hand)
    q_little = retarget(angles(little_mcp=80, little_pip=90), hand)
    assert np.allclose(q_open, q_little)


def test_allegro_dip_is_two_thirds_of_pip_and_mcp_maps_to_j1():
    hand = load_hand("allegro")
    q = dict(zip(hand.joint_names, retarget(angles(index_mcp=40, index_pip=60, ring_pip=30), hand)))
    assert q["ffj1"] == pytest.approx(np.deg2rad(40))
    assert q["ffj2"] == pytest.approx(np.deg2rad(60))
    assert q["ffj3"] == pytest.approx(np.deg2rad(60) * 2 / 3, rel=1e-3)
    assert q["rfj3"] == pytest.approx(np.deg2rad(30) * 2 / 3, rel=1e-3)
    assert q["ffj0"] == q["mfj0"] == q["rfj0"] == hand.raw["abduction_rad"]


def test_allegro_thumb_opens_beside_the_palm_and_follows_mcp_and_ip_with_its_fitted_gains():
    hand = load_hand("allegro")
    t = hand.raw["thumb"]
    thumb = ["thj0", "thj1", "thj2", "thj3"]
    q0 = dict(zip(hand.joint_names, retarget(angles(), hand)))
    q1 = dict(zip(hand.joint_names, retarget(angles(thumb_mcp=40, thumb_pip=50), hand)))
    assert [q0[j] for j in thumb] == pytest.approx(t["open_rad"])
    want = np.array(t["open_rad"]) + np.array(t["per_mcp"]) * np.deg2rad(40) + np.array(t["per_ip"]) * np.deg2rad(50)
    assert [q1[j] for j in thumb] == pytest.approx(np.clip(want, hand.lower[12:], hand.upper[12:]))
    assert q1["thj0"] > q0["thj0"] + 0.5  # flexing the thumb swings it across the palm (opposition)


def test_targets_are_clamped_to_the_hand_model_limits():
    hand = load_hand("allegro")
    q = retarget(np.full(10, 170.0), hand)
    assert (q <= hand.upper + 1e-12).all() and (q >= hand.lower - 1e-12).all()
    assert q[hand.joint_names.index("ffj1")] == pytest.approx(1.61)


def test_five_finger_hand_maps_directly_with_dip_coupling():
    hand = load_hand("five")
    q = dict(zip(hand.joint_names, retarget(angles(little_mcp=30, little_pip=45), hand)))
    assert q["little_mcp"] == pytest.approx(np.deg2rad(30))
    assert q["little_dip"] == pytest.approx(np.deg2rad(45) * hand.raw["dip_from_pip"])


def test_unknown_hand_names_the_known_ones():
    with pytest.raises(TeleFMGError, match="allegro"):
        load_hand("shadow")


def test_mjcf_models_have_an_actuator_and_matching_range_for_every_joint():
    pytest.importorskip("mujoco")
    from teleop.hand_model import hand_spec

    for name in ("allegro", "five"):
        hand = load_hand(name)
        m = hand_spec(hand).compile()
        for j, lo, hi in zip(hand.joint_names, hand.lower, hand.upper):
            assert m.actuator(f"{j}_act") is not None
            assert np.allclose(m.jnt_range[m.joint(j).id], [lo, hi])


def test_the_allegro_is_the_real_v3_model_with_its_meshes_and_licence():
    pytest.importorskip("mujoco")
    from teleop.hand_model import hand_spec

    hand = load_hand("allegro")
    assert hand.mjcf.name == "right_hand.xml" and (hand.mjcf.parent / "LICENSE").read_text().startswith("Copyright")
    m = hand_spec(hand).compile()
    assert m.nmesh >= 10 and m.nu == 16 and m.nq == 16  # the palm is fixed: no free joint
    assert m.body("palm").id == 1 and m.body_parentid[1] == 0


@pytest.mark.parametrize("scenario", ["protocol", "tasks", "attempts", "all", "calibration"])
def test_retargeted_scenario_poses_stay_inside_the_real_hands_joint_limits(scenario):
    """Every pose the emulator's users make lands inside the limits of the compiled real model (not
    just the JSON's copy of them); the grasps' own poses need no clamping, so their shape is kept."""
    pytest.importorskip("mujoco")
    from hil_sim.scenarios import make_scenario
    from hil_sim.users import get_user
    from telefmg.hand.poses import GRASPS
    from teleop.hand_model import hand_spec
    from teleop.retarget import _targets

    hand = load_hand("allegro")
    m = hand_spec(hand).compile()
    rng = np.array([m.jnt_range[m.joint(j).id] for j in hand.joint_names])
    for user in ("train", "user2", "pop3"):
        state = make_scenario(scenario, 2.0, 4, user=get_user(user)).sample(np.arange(0.0, 120.0, 0.05))
        q = np.stack([retarget(a, hand) for a in state.angles])
        assert (q >= rng[:, 0] - 1e-9).all() and (q <= rng[:, 1] + 1e-9).all()
    for name, (pose, _) in GRASPS.items():
        raw = _targets(np.deg2rad(pose), hand)
        assert ((raw >= rng[:, 0]) & (raw <= rng[:, 1])).all(), name


def test_the_shipped_five_finger_hand_is_what_its_generator_writes():
    import json

    from teleop.hands.make_mjcf import HERE, build

    cfg = json.loads((HERE / "five.json").read_text())
    assert (HERE / cfg["mjcf"]).read_text() == build(cfg), "run python -m teleop.hands.make_mjcf"
