"""Natural motion (the paper's protocol as a person moves) and the population of virtual users."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from hil_sim.scenarios import make_scenario
from hil_sim.users import USERS, get_user, population
from telefmg.errors import TeleFMGError
from telefmg.hand.poses import MAX_DEG

CLI = [str(Path(sys.executable).with_name("telefmg"))]


def _protocol(user: str = "train", minutes: float = 5.0, seed: int = 4):
    sc = make_scenario("protocol", minutes, seed, user=get_user(user))
    t = np.arange(0, sc.duration_s, 0.025)
    return sc, sc.sample(t)


def _move_starts(x: np.ndarray) -> np.ndarray:
    moving = np.abs(np.diff(x)) / 0.025 > 0.5  # deg/s
    return np.flatnonzero(np.diff(moving.astype(int)) == 1)


def _wrist_starts_with_fingers(h) -> float:
    """Share of the wrist's moves that start within 25 ms of some finger joint's move."""
    fingers = np.unique(np.concatenate([_move_starts(h.angles[:, j]) for j in range(10)]))
    return float(np.mean([np.abs(fingers - s).min() <= 1 for s in _move_starts(h.wrist[:, 0])]))


def test_protocol_moves_like_a_person_not_keyframes():
    sc, h = _protocol()
    assert [s[2] for s in sc.segments] == ["relax", "fingers_1", "fingers_2", "fingers_3", "fingers_4", "fingers_5"]
    # keyframes move the wrist exactly when the fingers move; a person's arm has its own timeline
    keyed = make_scenario("keyframed", 5.0, 4)
    assert _wrist_starts_with_fingers(keyed.sample(h.t)) > 0.9
    assert _wrist_starts_with_fingers(h) < 0.5
    moving = h.t > 10
    speed = np.abs(np.diff(h.angles[moving], axis=0)).max(1) / 0.025  # fastest joint, deg/s
    peaks = np.percentile(speed[speed > 5], [10, 90])
    assert peaks[1] > 3 * peaks[0]  # speeds vary move to move
    assert np.all(h.angles >= 0) and np.all(h.angles <= MAX_DEG + 1e-9)
    # the wrist, the forearm and the arm move while the fingers do
    assert np.ptp(h.wrist[moving, 0]) > 20 and np.ptp(h.rotation[moving]) > 30
    assert np.abs(h.arm_acc[moving]).max() > 1.0  # m/s^2
    assert np.abs(h.arm_acc[h.t < 9]).max() == 0  # still while the baseline is taken


def test_single_finger_phase_drags_the_neighbours_by_the_users_enslaving():
    sc, h = _protocol()
    seg = next(s for s in sc.segments if s[2] == "fingers_1")
    inside = (h.t >= seg[0]) & (h.t < seg[1])
    mcp = h.angles[inside, :5]
    corr = np.corrcoef(mcp.T)
    assert corr[2, 3] > 0.2  # middle and ring move together though one finger is chosen at a time
    assert corr[0, 3] < corr[2, 3]  # thumb and ring far less


def test_users_differ_in_their_own_mcp_pip_coupling():
    ratios = []
    for user in ("train", "user3"):
        _, h = _protocol(user)
        mcp, pip = h.angles[:, 1] - h.angles[0, 1], h.angles[:, 6] - h.angles[0, 6]
        ratios.append(float(np.polyfit(mcp, pip, 1)[0]))
    assert abs(ratios[0] - ratios[1]) > 0.05, ratios


def test_population_is_reproducible_and_drawn_from_the_anthropometric_model():
    a, b = population(3), population(3)
    assert a == b and [u.name for u in a] == ["pop0", "pop1", "pop2"]
    assert get_user("pop1") == a[1]
    big = population(600)
    lengths = np.array([u.forearm_length_cm for u in big])
    lower = np.array([u.lower_circumference_cm for u in big])
    assert 24.5 < lengths.mean() < 27.0 and 1.5 < lengths.std() < 2.5
    assert 15.5 < lower.mean() < 17.5
    assert np.corrcoef(lengths, lower)[0, 1] > 0.3
    fat = np.array([u.anatomy["fat_mm"] for u in big])
    assert 2.0 < np.median(fat) < 6.0
    assert set(USERS) == {"train", "user1", "user2", "user3", "user4"}  # the paper's five stay named
    with pytest.raises(TeleFMGError, match="pop0 .. pop999999"):
        get_user("someone")


def test_sim_dataset_writes_one_file_per_generated_user(tmp_path):
    r = subprocess.run(
        CLI + ["sim-dataset", "--out", str(tmp_path), "--users", "2", "--sessions", "1", "--minutes", "0.3"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in tmp_path.glob("*.h5")) == ["pop0.h5", "pop1.h5"]
    from telefmg.recording.reader import list_sessions, load_session, open_recording

    f = open_recording(tmp_path / "pop1.h5")
    s = load_session(f, list_sessions(f)[0])
    f.close()
    assert s["user"]["name"] == "pop1" and s["user"]["forearm_length_cm"] == get_user("pop1").forearm_length_cm
    bad = subprocess.run(CLI + ["sim", "--user", "nobody"], capture_output=True, text=True, timeout=30)
    assert bad.returncode == 2 and "unknown user 'nobody'" in bad.stderr


def test_prompted_protocol_is_calibrates_prompts_then_the_protocol_in_one_donning():
    """`telefmg calibrate`'s timeline first (so its windows see the prompted poses), then natural
    motion; sampling across the switch is in order and has no jump."""
    from telefmg.hand.poses import PROMPT_HOLD_S, PROMPT_MOVE_S, PROMPT_REST_S, PROMPTS, prompt_windows

    sc = make_scenario("prompted_protocol", 3.0, 5, user=get_user("pop7"))
    names = [name for _, _, name in sc.segments]
    assert names[: len(PROMPTS) + 1] == ["relax", *PROMPTS] and names[len(PROMPTS) + 1] == "relax"
    switch = PROMPT_REST_S + len(PROMPTS) * (PROMPT_MOVE_S + PROMPT_HOLD_S)
    assert sc.duration_s == pytest.approx(180.0) and sc.segments[len(PROMPTS) + 1][0] == pytest.approx(switch)
    t = np.arange(0, sc.duration_s, 0.025)
    h = sc.sample(t)
    assert np.array_equal(h.t, t) and h.arm_acc.shape == (len(t), 3)
    near = np.abs(t[1:] - switch) < 0.5
    assert np.abs(np.diff(h.angles, axis=0))[near].max() < 3.0  # deg per frame: relaxed into relaxed, no jump
    for name, a, b in prompt_windows():  # the person holds something near each prompted pose
        held = h.angles[(t >= a) & (t <= b)]
        assert np.abs(held.mean(0) - PROMPTS[name]).mean() < 12.0, name
