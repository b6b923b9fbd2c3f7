"""Each non-ideality of the virtual forearm and glove shows in the emulator's output (hil_sim/README.md,
"Non-idealities"), and is gone when its strength is zero."""

import dataclasses
import json

import numpy as np
import pytest

from hil_sim.forearm import Forearm, SessionFit
from hil_sim.fsr import FsrArray
from hil_sim.glove import Glove
from hil_sim.hand_state import HandState
from hil_sim.realism import EFFECTS, Realism
from hil_sim.users import get_user
from telefmg.hand.glove import nominal_calibration
from telefmg.hand.poses import REST_POSE

DEFAULT = Realism.at()


def _fsr(**strengths) -> FsrArray:
    r = dataclasses.replace(Realism.ideal(), **strengths)
    return FsrArray(1, r, part_seed=1, session_rng=np.random.default_rng(0))


def _run(fsr: FsrArray, force: np.ndarray, dt: float = 0.025) -> np.ndarray:
    t = np.arange(len(force)) * dt
    return np.concatenate([fsr.resistance(force[i : i + 64, None], t[i : i + 64]) for i in range(0, len(t), 64)])[:, 0]


def test_every_strength_is_inside_its_sourced_range():
    for name, e in EFFECTS.items():
        assert e.low <= getattr(DEFAULT, name) <= e.high, name
        assert e.source, name


def test_fsr_hysteresis_loop_when_force_rises_and_falls():
    force = np.concatenate([np.linspace(0.5, 6, 200), np.linspace(6, 0.5, 200)])
    for h, expect in ((0.10, 0.10), (0.0, 0.0)):
        r = _run(_fsr(fsr_hysteresis=h), force)
        up, down = r[:200], r[200:][::-1]  # the same forces, rising then falling
        mid = slice(80, 160)  # away from the turning point, where the loop has closed
        gap = float(np.median((up[mid] - down[mid]) / up[mid]))
        assert gap == pytest.approx(expect, abs=0.02), (h, gap)


def test_fsr_creeps_over_log_time_under_a_held_load():
    force = np.full(int(1000 / 0.5), 2.0)
    r = _run(_fsr(fsr_creep_per_decade=0.05), force, dt=0.5)
    at = {s: r[int(s / 0.5)] for s in (10, 100, 999)}
    per_decade = [(at[10] - at[100]) / at[10], (at[100] - at[999]) / at[100]]
    assert all(0.02 < d < 0.07 for d in per_decade), per_decade
    flat = _run(_fsr(), force, dt=0.5)
    assert np.ptp(flat) == 0


def test_fsr_turn_on_part_spread_and_warming():
    r = Realism.at()
    parts = FsrArray(4000, r, part_seed=3, session_rng=np.random.default_rng(0))
    assert np.std(np.log(parts.part_gain)) == pytest.approx(r.fsr_part_spread, rel=0.1)
    assert np.all((parts.turn_on >= 0.5 * r.fsr_turn_on_n) & (parts.turn_on <= r.fsr_turn_on_n))
    one = _fsr(fsr_turn_on_n=0.2)
    below, above = _run(one, np.array([0.03]))[0], _run(_fsr(fsr_turn_on_n=0.2), np.array([3.0]))[0]
    assert below > 100 * above  # well below the turn-on force the part is near open
    warm = _fsr(fsr_temp_per_k=0.0025, skin_warming_k=4.0)
    r_warm = _run(warm, np.full(int(1800 / 1.0), 2.0), dt=1.0)
    expected = 1 - (1 + 0.0025 * 4.0 * (1 - np.exp(-3.0))) ** -0.9  # 30 min = 3 time constants of warming
    assert (r_warm[0] - r_warm[-1]) / r_warm[0] == pytest.approx(expected, rel=0.05)


def _forearm(realism: Realism, seed: int = 1) -> Forearm:
    user = get_user("train")
    return Forearm(user, SessionFit.random(np.random.default_rng(seed), realism), seed, noise_v=0.0, realism=realism)


def _hold(n: int, dt: float = 0.025, angles=None, rotation=0.0, acc=None) -> HandState:
    t = np.arange(n) * dt
    a = np.tile(REST_POSE if angles is None else angles, (n, 1)).astype(float)
    return HandState(t, a, np.zeros((n, 2)), np.full(n, rotation), np.zeros(n), acc)


def test_a_held_pose_drifts_over_tens_of_minutes():
    pose = REST_POSE + np.array([0, 40, 40, 0, 0, 0, 50, 50, 0, 0])
    drift = {}
    for name, r in (("default", DEFAULT), ("ideal", Realism.ideal())):
        fa = _forearm(r)
        h = _hold(20 * 60, dt=1.0, angles=pose)
        f = np.concatenate([fa.forces(_slice(h, i)) for i in range(0, len(h), 64)])
        r_fsr = np.concatenate([fa.fsr.resistance(f[i : i + 64], h.t[i : i + 64]) for i in range(0, len(h), 64)])
        drift[name] = float(np.median(np.abs(np.log(r_fsr[-1] / r_fsr[60]))))
    assert drift["default"] > 0.03 and drift["ideal"] < 1e-6, drift


def _slice(h: HandState, i: int, n: int = 64) -> HandState:
    acc = None if h.arm_acc is None else h.arm_acc[i : i + n]
    return HandState(
        h.t[i : i + n], h.angles[i : i + n], h.wrist[i : i + n], h.rotation[i : i + n], h.grip[i : i + n], acc
    )


def _pattern(r: Realism, rotation: float) -> np.ndarray:
    fa = _forearm(r)
    return fa.forces(_hold(40, rotation=rotation))[-1]


def test_forearm_rotation_turns_the_band_on_the_skin():
    slip = dataclasses.replace(Realism.ideal(), skin_slip_per_rotation=0.3)
    moved = _pattern(slip, 60.0) - _pattern(Realism.ideal(), 60.0)
    assert np.abs(moved).max() > 0.05  # N: the same arm, the band turned 18 deg on it
    still = dataclasses.replace(Realism.ideal(), skin_slip_per_rotation=0.0)
    assert np.abs(_pattern(still, 60.0) - _pattern(Realism.ideal(), 60.0)).max() == 0


def test_arm_acceleration_presses_the_band_on_one_side_and_lifts_the_other():
    r = dataclasses.replace(Realism.ideal(), band_load_share=1.0)
    fa = _forearm(r)
    still = fa.forces(_hold(8))[-1]
    up = np.tile([0.0, 0.0, 8.0], (8, 1))  # the arm accelerating upward: the band's inertia pushes down
    fa2 = _forearm(r)
    pushed = fa2.forces(_hold(8, acc=up))[-1]
    d = pushed - still
    assert d.max() > 0.3 and d.min() < -0.3  # N, about 0.55 kg x 8 m/s^2 shared round the rings


def test_glove_labels_carry_an_error_against_the_truth():
    t = np.arange(0, 30, 0.025)
    swing = 45 + 40 * np.sin(2 * np.pi * t / 4)[:, None] * np.ones(10)
    h = HandState(t, swing, np.zeros((len(t), 2)), np.zeros(len(t)), np.zeros(len(t)))
    cal = nominal_calibration()
    err = {}
    for name, r in (("default", DEFAULT), ("ideal", Realism.ideal())):
        g = Glove(3, noise_v=0.0, realism=r)
        g.offset_deg[:] = 0.0  # the per-session offset is calibrated away; look at what is not
        volts, _ = g.sensor_volts(h)
        angles = cal.apply(volts / 3.3 * 4095)
        err[name] = float(np.abs(angles - swing).mean())
    assert err["default"] > 1.0 and err["ideal"] < 0.8, err


@pytest.mark.parametrize(
    "effect",
    [
        "effort_sd",
        "sweat_drift_sd",
        "contact_spread",
        "skin_slip_per_rotation",
        "belly_shift_cm",
        "wrist_shift_cm_per_60deg",
        "migration_cm_per_hour",
        "band_load_share",
        "don_rotation_deg",
        "don_shift_cm",
        "don_tension_sd",
    ],
)
def test_each_skin_and_band_effect_reaches_the_sensors_and_vanishes_at_zero(effect):
    from hil_sim.scenarios import make_scenario

    user = get_user("train")
    motion = make_scenario("protocol", 1.0, 2, user=user)
    h = motion.sample(np.arange(0, 60, 0.025))

    def forces(r: Realism) -> np.ndarray:
        fa = Forearm(user, SessionFit.random(np.random.default_rng(4), r), 4, noise_v=0.0, realism=r)
        return np.concatenate([fa.forces(_slice(h, i)) for i in range(0, len(h), 64)])

    base = forces(Realism.ideal())
    on = forces(dataclasses.replace(Realism.ideal(), **{effect: getattr(Realism.at(1.0), effect)}))
    assert np.abs(on - base).max() > 0.02  # N on some sensor at some moment
    assert np.array_equal(forces(dataclasses.replace(Realism.ideal(), **{effect: 0.0})), base)


def test_a_thicker_fat_layer_spreads_a_muscle_over_more_sensors():
    spread = {}
    for fat in (1.5, 10.0):
        user = get_user("train")
        user = type(user)(
            f"fat-{fat}", user.forearm_length_cm, user.lower_circumference_cm, user.upper_circumference_cm
        )
        user.__dict__["anatomy"] = {**get_user("train").anatomy, "fat_mm": fat}  # only the fat differs
        fa = _forearm_of(user)
        rest = fa.forces(_hold(40))[-1]
        fa = _forearm_of(user)
        flexed = fa.forces(_hold(40, angles=REST_POSE + np.array([0, 60, 0, 0, 0, 0, 70, 0, 0, 0])))[-1]
        d = np.abs(flexed - rest)
        spread[fat] = float(d.sum() ** 2 / (d**2).sum())  # participation ratio: sensors that see it
    assert spread[10.0] > 1.1 * spread[1.5], spread


def _forearm_of(user) -> Forearm:
    r = Realism.ideal()
    return Forearm(user, SessionFit.random(np.random.default_rng(1), r), 1, noise_v=0.0, realism=r)


def test_a_dataset_can_switch_one_effect_off_and_records_it(tmp_path):
    from hil_sim.dataset import generate_dataset
    from telefmg.errors import TeleFMGError
    from telefmg.recording.reader import open_recording

    kw = {"user": "train", "sessions": 1, "minutes": 0.3, "seed": 3}
    on = generate_dataset(tmp_path / "on", **kw)
    off = generate_dataset(tmp_path / "off", **kw, effects={"migration_cm_per_hour": 0.0, "sweat_drift_sd": 0.0})
    with open_recording(on) as a, open_recording(off) as b:
        realism_on, realism_off = (json.loads(f["session_000"].attrs["band_info"])["realism"] for f in (a, b))
        raw_on, raw_off = a["session_000/band/raw"][()], b["session_000/band/raw"][()]
    assert realism_off["migration_cm_per_hour"] == 0.0 and realism_off["sweat_drift_sd"] == 0.0
    assert realism_on["migration_cm_per_hour"] == DEFAULT.migration_cm_per_hour > 0
    assert {k: v for k, v in realism_off.items() if k not in ("migration_cm_per_hour", "sweat_drift_sd")} == {
        k: v for k, v in realism_on.items() if k not in ("migration_cm_per_hour", "sweat_drift_sd")
    }
    assert raw_on.shape == raw_off.shape and not np.array_equal(raw_on, raw_off)
    with pytest.raises(TeleFMGError, match="unknown effect.*sweat_drift_sd"):
        generate_dataset(tmp_path / "bad", **kw, effects={"sweat": 0.0})
    assert not (tmp_path / "bad").exists()  # refused before anything was written
