"""Virtual users: the paper's five named profiles and a population of any size.

Anthropometry (cm) of population members is drawn from a mixed-sex normal model rounded from the
ANSUR II summary statistics (Gordon et al. 2014, NATICK/TR-15/007; see hil_sim/README.md); every
user, named or drawn, carries its own anatomy (seeded by its name): subcutaneous fat, muscle
strength, how much each finger drags its neighbours (enslaving) and how its PIP follows its MCP.
"""

from __future__ import annotations

import re
import zlib
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

__all__ = ["User", "USERS", "get_user", "population", "is_user_name", "USER_NAMES_HELP"]

# Neighbour enslaving (fraction of a moving finger's flexion its neighbour follows), thumb..little,
# from the individuation indices of Haeger-Ross & Schieber 2000 (thumb and index most independent,
# middle and ring least); each user scales it by lognormal(0, 0.3).
_ENSLAVE_NEIGHBOURS = (0.05, 0.2, 0.35, 0.4)  # thumb-index, index-middle, middle-ring, ring-little


@dataclass(frozen=True)
class User:
    name: str
    forearm_length_cm: float
    lower_circumference_cm: float  # near the wrist
    upper_circumference_cm: float  # near the elbow

    @property
    def rng_seed(self) -> int:
        return zlib.crc32(self.name.encode())

    @cached_property
    def anatomy(self) -> dict[str, Any]:
        """The user's own anatomy, the same every session: drawn from the name's seed."""
        rng = np.random.default_rng(self.rng_seed + 17)
        enslave = np.zeros((5, 5))
        for i, c in enumerate(_ENSLAVE_NEIGHBOURS):
            enslave[i, i + 1] = enslave[i + 1, i] = c * rng.lognormal(0, 0.3)
        return {
            # forearm subcutaneous fat, mm (ultrasound: a few mm; Stoerchle et al. 2018)
            "fat_mm": float(np.clip(rng.lognormal(np.log(4.0), 0.35), 1.5, 12.0)),
            "strength": float(rng.lognormal(0, 0.2)),  # muscle force per unit drive
            "enslave": enslave,
            "pip_per_mcp": np.clip(rng.normal(1.0, 0.2, 5), 0.6, 1.5),  # natural PIP/MCP ratio per finger
        }


USERS = {
    u.name: u
    for u in (
        User("train", 28.0, 17.5, 24.0),
        User("user1", 27.0, 17.0, 25.0),
        User("user2", 28.0, 18.0, 27.0),
        User("user3", 23.0, 16.5, 21.0),
        User("user4", 30.0, 19.5, 29.0),
    )
}
_POP = re.compile(r"^pop(\d{1,6})$")
USER_NAMES_HELP = f"{', '.join(USERS)} or pop0 .. pop999999 (a member of the generated population)"

# (mean, sd) in cm, men and women, rounded from ANSUR II: forearm length (radiale-stylion),
# wrist circumference, forearm circumference (flexed, the widest part near the elbow).
_ANTHRO = {
    "m": ((27.0, 1.4), (17.5, 0.9), (30.0, 1.8)),
    "f": ((24.3, 1.3), (15.3, 0.8), (25.5, 1.6)),
}
_ANTHRO_CORR = 0.5  # the three are positively correlated (body size)


def _population_member(k: int) -> User:
    rng = np.random.default_rng(zlib.crc32(f"population-{k}".encode()))
    stats = _ANTHRO["m" if rng.random() < 0.5 else "f"]
    cov = np.full((3, 3), _ANTHRO_CORR) + (1 - _ANTHRO_CORR) * np.eye(3)
    z = rng.multivariate_normal(np.zeros(3), cov)
    length, lower, upper = (m + s * zi for (m, s), zi in zip(stats, z, strict=True))
    return User(f"pop{k}", round(float(length), 1), round(float(lower), 1), round(float(upper), 1))


def population(n: int, start: int = 0) -> list[User]:
    """n generated users, pop<start> .. pop<start+n-1>; member k is the same in every call."""
    return [_population_member(k) for k in range(start, start + n)]


def is_user_name(name: str) -> bool:
    return name in USERS or _POP.match(name) is not None


def get_user(name: str) -> User:
    from telefmg.errors import ErrorCode, TeleFMGError

    if name in USERS:
        return USERS[name]
    m = _POP.match(name)
    if m is None:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"unknown user {name!r}; choose {USER_NAMES_HELP}")
    return _population_member(int(m.group(1)))
