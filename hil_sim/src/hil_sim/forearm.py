"""Virtual forearm: hand state -> muscle activation -> skin pressure -> FSR-400 -> divider voltage.

Equations, parameter values and sources: hil_sim/README.md ("Virtual forearm", "Non-idealities").
  drive    u_m = clip(terms in flexion, velocity, grip, wrist, rotation; 0, 1) x effort_m(t) x strength
  dynamics a_m += (1 - exp(-dt / tau)) (u_m - a_m), tau = 30 ms rising, 60 ms falling
  geometry sensors at phi_s + slip x rotation + migration, z_s + wrist shift + migration;
           muscle bellies shorten toward the elbow as they contract
  pressure P_s = sum_m g_m a_m A_m exp(-dphi^2 / 2 sphi'^2 - dz^2 / 2 sz'^2), sigma' widened by the fat
           layer (sigma'^2 = sigma^2 + (1.5 fat)^2) and A_m = sigma / sigma' keeping the load
  tissue   P'_s = (lag(P_s, 150 ms) + 0.15 lag(P_s, 2 s)) / 1.15  (viscoelastic skin)
  force    F_s = T c_s sweat_s(t) (F0 + k_p P'_s) - share (u_s . m_ring (g - a))  (band inertia)
  FSR-400  fsr.FsrArray: turn-on, part spread, creep, hysteresis, warming
  divider  V_s = 3.3 V * 4.7 kOhm / (R_s + 4.7 kOhm);  node tau_s = (R_s || 4.7 kOhm) * 2.2 nF
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, cast

import numpy as np

from telefmg.protocol import BAND_CHANNELS as N
from telefmg.protocol import BAND_GRID_COLS as COLS

from .fsr import FsrArray
from .hand_state import HandState
from .realism import Realism
from .users import User

__all__ = ["Forearm", "SessionFit", "MUSCLES", "sensor_layout", "VREF", "R_DIVIDER", "NODE_CAP_F", "BAND_MASS_KG"]

VREF, R_DIVIDER, NODE_CAP_F = 3.3, 4700.0, 2.2e-9
F0_N, KP_N = 0.6, 7.0
TAU_RISE_S, TAU_FALL_S = 0.030, 0.060
TAU_TISSUE_S, TAU_RELAX_S, RELAX_GAIN = 0.15, 2.0, 0.15
UPPER_BAND_CM = 6.0  # from the elbow crease
LOWER_BAND_FROM_WRIST_CM = 9.0
BAND_MASS_KG = 0.55  # both bands with the controller (the paper's band)
GRAVITY = np.array([0.0, 0.0, -9.81])
FAT_SPREAD = 1.5  # pressure under an elastic layer spreads over about its thickness (x1.5)
EFFORT_TAU_S, SWEAT_TAU_S = 3.0, 600.0
DRIFT_SMOOTH_S = 20.0  # sweat and band migration change over tens of seconds, not from frame to frame


@dataclass(frozen=True)
class Muscle:
    name: str
    phi_deg: float  # around the forearm: 0 volar midline, 90 radial, 180 dorsal, 270 ulnar
    z_frac: float  # belly centre along the forearm, 0 elbow .. 1 wrist
    sphi_deg: float
    sz_frac: float
    gain: float
    finger: int  # 0..4 thumb..little, -1 none
    role: str  # flexor, extensor, wrist_flex, wrist_ext, pronator, supinator, grip


def _muscles() -> tuple[Muscle, ...]:
    m = []
    for i, f in enumerate(range(1, 5)):  # index..little
        m.append(Muscle(f"fds_{f}", -25 + 15 * i, 0.45, 22, 0.16, 1.0, f, "flexor"))
        m.append(Muscle(f"fdp_{f}", 300 + 12 * i, 0.40, 30, 0.20, 0.7, f, "flexor"))
        m.append(Muscle(f"edc_{f}", 165 + 12 * i, 0.40, 20, 0.18, 0.8, f, "extensor"))
    m += [
        Muscle("fpl", 60, 0.60, 20, 0.15, 0.8, 0, "flexor"),
        Muscle("epl_apl", 135, 0.62, 22, 0.15, 0.6, 0, "extensor"),
        Muscle("fcr", 30, 0.30, 18, 0.20, 0.8, -1, "wrist_flex"),
        Muscle("fcu", 285, 0.35, 18, 0.22, 0.8, -1, "wrist_flex"),
        Muscle("ecr", 115, 0.25, 20, 0.20, 0.9, -1, "wrist_ext"),
        Muscle("ecu", 220, 0.35, 18, 0.22, 0.7, -1, "wrist_ext"),
        Muscle("pronator_teres", 50, 0.12, 25, 0.12, 0.7, -1, "pronator"),
        Muscle("supinator", 150, 0.12, 25, 0.12, 0.6, -1, "supinator"),
        Muscle("brachioradialis", 95, 0.20, 22, 0.25, 0.6, -1, "grip"),
    ]
    return tuple(m)


MUSCLES = _muscles()


def sensor_layout(user: User, rot_deg: float = 0.0, shift_cm: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Channel -> (phi deg, z cm from elbow) for the 4x7 grid (rows 0-1 upper band, 2-3 lower)."""
    length = user.forearm_length_cm
    z_rows = [
        UPPER_BAND_CM - 1.5,
        UPPER_BAND_CM + 1.5,
        length - LOWER_BAND_FROM_WRIST_CM - 1.5,
        length - LOWER_BAND_FROM_WRIST_CM + 1.5,
    ]
    phi = np.array([rot_deg + 360.0 * (ch % COLS) / COLS for ch in range(N)])
    z = np.array([z_rows[ch // COLS] + shift_cm for ch in range(N)])
    return phi, z


@dataclass
class SessionFit:
    """How the band sits on this donning: put on anew each time."""

    rot_deg: float
    shift_cm: float
    tension: float
    contact: np.ndarray  # (28,) each sensor's contact with the skin this donning

    @classmethod
    def random(cls, rng: np.random.Generator, realism: Realism | None = None) -> SessionFit:
        r = realism or Realism.at()
        return cls(
            rng.uniform(-r.don_rotation_deg, r.don_rotation_deg),
            rng.uniform(-r.don_shift_cm, r.don_shift_cm),
            max(0.5, rng.normal(1.0, r.don_tension_sd)),
            rng.lognormal(0, r.contact_spread, N) if r.contact_spread else np.ones(N),
        )


def _drive_terms(
    angles: np.ndarray, vel: np.ndarray, wrist: np.ndarray, rotation: np.ndarray, grip: np.ndarray
) -> np.ndarray:
    """Each muscle's drive (T, M) from flexion, flexion velocity, grip, wrist and rotation."""
    flex = np.stack([(angles[:, f] / 90.0 + angles[:, 5 + f] / 100.0) / 2 for f in range(5)], axis=1)
    fvel = np.stack([(vel[:, f] / 90.0 + vel[:, 5 + f] / 100.0) / 2 for f in range(5)], axis=1)
    wf, wd, rot = wrist[:, 0] / 60.0, wrist[:, 1] / 30.0, rotation / 80.0
    u = np.zeros((len(angles), len(MUSCLES)))
    for j, m in enumerate(MUSCLES):
        if m.role == "flexor":
            u[:, j] = 0.55 * flex[:, m.finger] + 0.25 * np.maximum(fvel[:, m.finger], 0) + 0.6 * grip
        elif m.role == "extensor":
            u[:, j] = 0.12 + 0.45 * np.maximum(-fvel[:, m.finger], 0) + 0.2 * grip - 0.1 * flex[:, m.finger]
        elif m.role == "wrist_flex":
            side = np.maximum(wd, 0) if m.name == "fcr" else np.maximum(-wd, 0)
            u[:, j] = 0.6 * np.maximum(wf, 0) + 0.3 * side + 0.25 * grip
        elif m.role == "wrist_ext":
            side = np.maximum(wd, 0) if m.name == "ecr" else np.maximum(-wd, 0)
            u[:, j] = 0.6 * np.maximum(-wf, 0) + 0.3 * side + 0.45 * grip
        elif m.role == "pronator":
            u[:, j] = 0.6 * np.maximum(rot, 0)
        elif m.role == "supinator":
            u[:, j] = 0.6 * np.maximum(-rot, 0)
        else:
            u[:, j] = 0.3 * grip + 0.2 * np.abs(rot)
    return u


def _lag(x: np.ndarray, state: np.ndarray, dts: np.ndarray, tau_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A first-order lag of the series x (T, n), sample by sample from state: (the lagged series, new state)."""
    k = 1 - np.exp(-dts / tau_s)
    out = np.empty_like(x)
    for i in range(len(dts)):
        state = state + k[i] * (x[i] - state)
        out[i] = state
    return out, state


class _OrnsteinUhlenbeck:
    """Unit-variance noise with time constant tau, advanced sample by sample (state across chunks).
    With smooth_s, the path also passes a first-order low-pass: a slow physical drift (sweat, a band
    sliding) has no frame-to-frame jitter, whereas a bare OU path's increments grow as sqrt(dt) and put
    20-27 counts of spread into a 2.5 s rest. The long-run variance is kept at 1."""

    def __init__(self, n: int, tau_s: float, rng: np.random.Generator, smooth_s: float = 0.0) -> None:
        self.tau, self.rng, self.smooth = tau_s, rng, smooth_s
        self.x = rng.normal(0, 1, n)
        self.y = self.x.copy()  # the low-passed path
        self.gain = np.sqrt((tau_s + smooth_s) / tau_s)  # a low-pass of an OU keeps tau / (tau + smooth) of it

    def run(self, dts: np.ndarray) -> np.ndarray:
        out = np.empty((len(dts), len(self.x)))
        a = np.exp(-dts / self.tau)
        noise = self.rng.normal(0, 1, out.shape) * np.sqrt(1 - a**2)[:, None]
        x = self.x
        for i in range(len(dts)):
            x = a[i] * x + noise[i]
            out[i] = x
        self.x = x
        if not self.smooth:
            return out
        out, self.y = _lag(out, self.y, dts, self.smooth)
        return cast(np.ndarray, out * self.gain)


class Forearm:
    """Stateful forward model for one user and one session; call sensor_volts() on consecutive chunks."""

    def __init__(
        self, user: User, fit: SessionFit, seed: int = 0, noise_v: float = 0.0015, realism: Realism | None = None
    ) -> None:
        self.user, self.fit, self.noise_v = user, fit, noise_v
        self.r = r = realism or Realism.at()
        anatomy = user.anatomy
        urng = np.random.default_rng(user.rng_seed)  # anatomy varies between people, not sessions
        self._rng = np.random.default_rng(seed)
        m = MUSCLES
        self.phi_m = np.array([x.phi_deg for x in m]) + urng.normal(0, 7, len(m))
        self.z_m = np.array([x.z_frac for x in m]) * user.forearm_length_cm + urng.normal(0, 0.8, len(m))
        mid_circ = (user.lower_circumference_cm + user.upper_circumference_cm) / 2
        sphi_cm = np.array([x.sphi_deg for x in m]) / 360.0 * mid_circ  # widths given in degrees round mid-forearm
        sz = np.array([x.sz_frac for x in m]) * user.forearm_length_cm
        spread = FAT_SPREAD * anatomy["fat_mm"] / 10.0
        sphi_eff, sz_eff = np.hypot(sphi_cm, spread), np.hypot(sz, spread)
        self.amp = (sphi_cm / sphi_eff) * (sz / sz_eff)
        self.circ_cm = np.array([user.upper_circumference_cm] * 14 + [user.lower_circumference_cm] * 14)
        self.sphi_deg = sphi_eff[:, None] / self.circ_cm[None, :] * 360.0  # (M, 28), per ring
        self.sz = sz_eff
        scale_upper = (user.upper_circumference_cm / 24.0) ** 2
        self.gain = np.array([x.gain for x in m]) * scale_upper * urng.lognormal(0, 0.15, len(m)) * anatomy["strength"]
        self.phi_s0, self.z_s0 = sensor_layout(user, fit.rot_deg, fit.shift_cm)
        self.fsr = FsrArray(N, r, part_seed=1234, session_rng=self._rng)
        self._effort = _OrnsteinUhlenbeck(len(m), EFFORT_TAU_S, self._rng)
        self._sweat = _OrnsteinUhlenbeck(N, SWEAT_TAU_S, self._rng, smooth_s=DRIFT_SMOOTH_S)
        self._walk = np.zeros(2)  # the band's random walk since donning (phi deg, z cm) ...
        self._migration = np.zeros(2)  # ... and where it is: the walk low-passed (a band slides smoothly)
        self.activation = np.zeros(len(m))
        self._tone: np.ndarray | None = None  # the session's first state's drive: every scenario starts relaxed
        self._prev: np.ndarray | None = None
        self._prev_t: float | None = None
        self._lags: list[Any] | None = None

    def _dts(self, t: np.ndarray) -> np.ndarray:
        first = t[0] - 0.025 if self._prev_t is None else self._prev_t
        return np.maximum(np.diff(np.concatenate([[first], t])), 1e-6)

    def drive(self, h: HandState, dts: np.ndarray) -> np.ndarray:
        """Target activation (T, M) from hand state, including joint velocities."""
        x = np.concatenate([h.angles, h.wrist, h.rotation[:, None]], axis=1)
        prev = x[:1] if self._prev is None else self._prev[None, :]
        vel = np.diff(np.concatenate([prev, x]), axis=0) / dts[:, None]
        self._prev = x[-1].copy()
        u = _drive_terms(h.angles, vel[:, :10], h.wrist, h.rotation, h.grip)
        if self._tone is None:  # the person's own relaxed hand (slightly flexed or not) is rest tone, not effort
            self._tone = u[0].copy()
        sd = self.r.effort_sd
        if sd:  # a pose is made with more or less co-contraction from moment to moment; rest tone is steady
            u = self._tone + (u - self._tone) * np.exp(sd * self._effort.run(dts) - sd**2 / 2)
        return cast(np.ndarray, np.clip(u, 0.0, 1.0))

    def activate(self, u: np.ndarray, dts: np.ndarray) -> np.ndarray:
        a = np.empty_like(u)
        state = u[0].copy() if self._prev_t is None else self.activation  # at rest long before t = 0
        k_rise, k_fall = 1 - np.exp(-dts / TAU_RISE_S), 1 - np.exp(-dts / TAU_FALL_S)
        for i in range(len(dts)):
            d = u[i] - state
            state = state + np.where(d > 0, k_rise[i], k_fall[i]) * d
            a[i] = state
        self.activation = state
        return a

    def _tissue(self, p: np.ndarray, dts: np.ndarray) -> np.ndarray:
        """Viscoelastic skin: two first-order lags of the muscle pressure."""
        if self._lags is None:
            self._lags = [p[0].copy(), p[0].copy()]
        fast, self._lags[0] = _lag(p, self._lags[0], dts, TAU_TISSUE_S)
        slow, self._lags[1] = _lag(p, self._lags[1], dts, TAU_RELAX_S)
        return cast(np.ndarray, (fast + RELAX_GAIN * slow) / (1 + RELAX_GAIN))

    def sensor_positions(self, h: HandState, dts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(phi deg, z cm), each (T, 28): the band slips with forearm rotation, the skin with the wrist,
        and the whole band creeps slowly over the session."""
        r = self.r
        step = self._rng.normal(0, 1, (len(dts), 2)) * np.sqrt(dts / 3600.0)[:, None] * r.migration_cm_per_hour
        target = self._walk + np.cumsum(step, axis=0)
        self._walk = target[-1]
        walk, self._migration = _lag(target, self._migration, dts, DRIFT_SMOOTH_S)
        phi = self.phi_s0[None, :] + r.skin_slip_per_rotation * h.rotation[:, None]
        phi = phi + walk[:, :1] / self.circ_cm[None, :] * 360.0
        lower = np.arange(N) >= N // 2  # the tendons slide under the lower band, less under the upper
        wrist = r.wrist_shift_cm_per_60deg * h.wrist[:, :1] / 60.0 * np.where(lower, 1.0, 0.3)[None, :]
        z = self.z_s0[None, :] + wrist + walk[:, 1:]
        return phi, z

    def band_load(self, h: HandState, phi: np.ndarray) -> np.ndarray:
        """(T, 28) N the band's own weight and inertia press into the skin (cosine share round a ring)."""
        acc = np.zeros((len(h), 3)) if h.arm_acc is None else h.arm_acc
        load = BAND_MASS_KG / 2 * (GRAVITY[None, :] - acc)  # per band, in the world frame (x along the arm)
        alpha = np.deg2rad(phi - 90.0 + h.rotation[:, None])  # sensor normal, 0 = up at mid-prone
        outward_dot_load = np.sin(alpha) * load[:, 1:2] + np.cos(alpha) * load[:, 2:3]
        return cast(np.ndarray, -self.r.band_load_share * outward_dot_load * (np.pi / COLS) / 2)

    def forces(self, h: HandState) -> np.ndarray:
        """Force (T, 28) in N on each FSR."""
        dts = self._dts(h.t)
        a = self.activate(self.drive(h, dts), dts)
        phi_s, z_s = self.sensor_positions(h, dts)
        z_m = self.z_m[None, :] - self.r.belly_shift_cm * a  # a contracting belly shortens toward the elbow
        dphi = (phi_s[:, None, :] - self.phi_m[None, :, None] + 180.0) % 360.0 - 180.0  # (T, M, 28)
        dz = z_s[:, None, :] - z_m[:, :, None]
        foot = np.exp(-(dphi**2) / (2 * self.sphi_deg[None] ** 2) - dz**2 / (2 * self.sz[None, :, None] ** 2))
        p = np.einsum("tm,tms->ts", a * self.gain * self.amp, foot)
        p = self._tissue(p, dts)
        sweat = np.exp(self.r.sweat_drift_sd * self._sweat.run(dts) - self.r.sweat_drift_sd**2 / 2)
        self._prev_t = float(h.t[-1])
        skin = self.fit.tension * self.fit.contact[None, :] * sweat * (F0_N + KP_N * p)
        outside = 0.0 if h.press_n is None else h.press_n  # the other hand pressing a cell
        return cast(np.ndarray, np.maximum(skin + self.band_load(h, phi_s) + outside, 0.0))

    def sensor_volts(self, h: HandState) -> tuple[np.ndarray, np.ndarray]:
        """(volts, node tau in us), each (T, 28), noise included."""
        r_fsr = self.fsr.resistance(self.forces(h), h.t)
        v = VREF * R_DIVIDER / (r_fsr + R_DIVIDER)
        v = v + self._rng.normal(0, self.noise_v, v.shape)
        tau_us = (r_fsr * R_DIVIDER / (r_fsr + R_DIVIDER)) * NODE_CAP_F * 1e6
        return np.clip(v, 0, VREF), tau_us
