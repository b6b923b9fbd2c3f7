"""Human joint angles (deg, JOINT_NAMES order) -> robot hand joint targets (rad), per hand config.

Allegro (4 fingers): the little finger is dropped; each finger's j0 (abduction) is fixed, j1 = MCP,
j2 = PIP, j3 (DIP) = 2/3 PIP; each thumb joint is its open-hand angle plus gains on the human
thumb's MCP and IP (the hand JSON's "thumb" block, fitted to the hand by hands/fit_thumb.py).
Five-finger hands map directly, DIP coupled to PIP.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.hand.joints import FINGERS

__all__ = ["HandConfig", "load_hand", "retarget", "HANDS_DIR"]

HANDS_DIR = Path(str(resources.files("teleop") / "hands"))  # package data: hand JSON and MJCF


@dataclass
class HandConfig:
    name: str
    joint_names: list[str]
    lower: np.ndarray
    upper: np.ndarray
    raw: dict
    path: Path
    # (offset, gains) of the retargeting map, built on the first retarget: edit `raw` before it
    _affine: tuple | None = None

    @property
    def mjcf(self) -> Path:
        return self.path.parent / self.raw["mjcf"]

    def open_pose(self) -> np.ndarray:
        q = np.clip(np.zeros(len(self.joint_names)), self.lower, self.upper)
        for name, v in self.raw.get("open_pose_rad", {}).items():
            q[self.joint_names.index(name)] = v
        return q

    def clamp(self, q: np.ndarray) -> np.ndarray:
        return np.clip(q, self.lower, self.upper)


def load_hand(name_or_path: str) -> HandConfig:
    p = Path(name_or_path)
    if not p.suffix:
        p = HANDS_DIR / f"{name_or_path}.json"
    if not p.exists():
        known = ", ".join(sorted(x.stem for x in HANDS_DIR.glob("*.json")))
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"unknown hand {name_or_path!r}; choose {known} or give a JSON file")
    raw = json.loads(p.read_text())
    names = [j for f in raw["fingers"].values() for j in f["joints"]]
    lim = raw["limits_rad"]
    missing = [n for n in names if n not in lim]
    if missing:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{p}: no limits for joints {', '.join(missing)}")
    return HandConfig(
        raw["name"], names, np.array([lim[n][0] for n in names]), np.array([lim[n][1] for n in names]), raw, p
    )


def retarget(angles_deg: np.ndarray, hand: HandConfig) -> np.ndarray:
    """(10,) human angles -> (n_joints,) clamped robot targets in rad."""
    if hand._affine is None:  # the mapping is affine in the angles: build it once per hand
        zero = _targets(np.zeros(10), hand)
        gains = np.stack([_targets(np.eye(10)[j], hand) - zero for j in range(10)], 1)
        probe = np.linspace(-0.3, 1.2, 10)
        if not np.allclose(_targets(probe, hand), zero + gains @ probe):
            raise TeleFMGError(
                ErrorCode.BAD_FILE,
                f"{hand.path}: the retargeting it describes is not affine in "
                "the joint angles; use gains and offsets only",
            )
        hand._affine = (zero, gains)
    offset, gains = hand._affine
    a = np.asarray(angles_deg, dtype=np.float64)
    if a.shape != (10,):
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT, f"retarget takes the 10 joint angles (MCP x5, PIP x5), got shape {a.shape}"
        )
    return hand.clamp(offset + gains @ np.deg2rad(a))


def _targets(a: np.ndarray, hand: HandConfig) -> np.ndarray:
    """The mapping itself, unclamped, from angles in rad."""
    mcp = {f: a[i] for i, f in enumerate(FINGERS)}
    pip = {f: a[5 + i] for i, f in enumerate(FINGERS)}
    cfg = hand.raw
    dip = float(cfg.get("dip_from_pip", 2.0 / 3.0))
    q = []
    for finger, spec in cfg["fingers"].items():
        n = len(spec["joints"])
        if finger == "thumb":
            t = cfg.get("thumb", {})
            if n == 4:  # Allegro: each joint affine in the human thumb's MCP and IP
                q += [
                    t["open_rad"][k] + t["per_mcp"][k] * mcp["thumb"] + t["per_ip"][k] * pip["thumb"] for k in range(4)
                ]
            else:  # CMC opposition fixed, MCP, IP
                q += [t.get("rotation_rad", 0.8), mcp["thumb"], pip["thumb"]]
        elif n == 4:  # abduction fixed, MCP, PIP, DIP = k * PIP
            q += [cfg.get("abduction_rad", 0.0), mcp[finger], pip[finger], dip * pip[finger]]
        else:  # MCP, PIP, DIP = k * PIP
            q += [mcp[finger], pip[finger], dip * pip[finger]]
    return np.array(q)
