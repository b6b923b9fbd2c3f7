"""Derives a 4-joint thumb's retargeting (the "thumb" block of a hand JSON) from the hand's own
geometry. The precision pinch is the grasp that needs the thumb exactly (its tip against the index
and middle tips across a 3 cm cube); the power grasps close on objects placed where the hand closes,
so they take the thumb where the pinch puts it. So: the thumb joints (and the cube's place) that make
the pinch's three contact roles press in as the task worlds require, with the fingers as retargeted;
then each joint moves linearly from its open-hand angle (OPEN_RAD: beside the palm, slightly
curled) to that pinch angle as the human thumb's MCP (opposition, roll, MCP joint) or IP (the tip
joint) goes from 0 to its pinch angle.

Run: python -m teleop.hands.fit_thumb [--hand allegro] [--write]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from telefmg.hand.joints import JOINT_NAMES
from telefmg.hand.poses import GRASPS

THUMB_MCP, THUMB_IP = JOINT_NAMES.index("thumb_mcp"), JOINT_NAMES.index("thumb_pip")
OPEN_RAD = (0.45, 0.0, 0.0, 0.0)  # opposition, roll, MCP, IP with the hand open
FROM_IP = (False, False, False, True)  # which joints follow the human IP (the rest follow MCP)


def pinch_thumb(hand, log=print) -> np.ndarray:
    """The thumb's joint angles (rad) that grip the pinch cube best with the retargeted fingers."""
    from scipy.optimize import minimize

    from ..grasp_objects import GRASP_OBJECTS, contact_cost
    from ..retarget import retarget
    from ..taskworld import GraspWorld

    thumb = [hand.joint_names.index(j) for j in hand.raw["fingers"]["thumb"]["joints"]]
    lo, hi = hand.lower[thumb], hand.upper[thumb]
    q = retarget(GRASPS["pinch"][0], hand)
    world = GraspWorld(hand, "pinch", q)
    cost = contact_cost(world, GRASP_OBJECTS["pinch"])
    place = np.r_[world.object_home, 2 * np.arctan2(world.object_quat[3], world.object_quat[0])]

    def total(x):
        qt = q.copy()
        qt[thumb] = np.clip(x[:4], lo, hi)
        return cost(x[4:], qt) + 1e-6 * np.sum((x[:4] - q[thumb]) ** 2)  # of equals, the nearest

    starts = [q[thumb]] + [lo + f * (hi - lo) for f in (0.3, 0.5, 0.7)]
    runs = [minimize(total, np.r_[s, place], method="Nelder-Mead", options={"maxiter": 8000}) for s in starts]
    best = min(runs, key=lambda r: r.fun)
    log(f"pinch: contact cost {best.fun:.1e} at thumb joints {np.round(best.x[:4], 3)}")
    return np.clip(best.x[:4], lo, hi)


def mapping(pinch_q: np.ndarray) -> dict:
    mcp, ip = np.deg2rad(GRASPS["pinch"][0][[THUMB_MCP, THUMB_IP]])
    slope = (np.asarray(pinch_q) - OPEN_RAD) / np.where(FROM_IP, ip, mcp)
    return {
        "open_rad": list(OPEN_RAD),
        "per_mcp": [0.0 if f else round(float(s), 3) for s, f in zip(slope, FROM_IP)],
        "per_ip": [round(float(s), 3) if f else 0.0 for s, f in zip(slope, FROM_IP)],
    }


def main(argv=None) -> None:
    from ..retarget import HANDS_DIR, load_hand

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hand", default="allegro")
    p.add_argument("--write", action="store_true", help="write the fitted map into the hand's JSON")
    a = p.parse_args(argv)
    hand = load_hand(a.hand)
    fitted = mapping(pinch_thumb(hand))
    print(json.dumps(fitted))
    if a.write:
        path = HANDS_DIR / f"{a.hand}.json"
        text = path.read_text()
        start = text.index('"thumb": {')
        end = text.index("}", start) + 1
        path.write_text(text[:start] + '"thumb": ' + json.dumps(fitted) + text[end:])
        print(path)


if __name__ == "__main__":
    main()
