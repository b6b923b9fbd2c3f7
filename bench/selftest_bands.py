"""The self-test against emulated bands: faulty ones (1-3 random faults each, seeded) and healthy ones
(users, seeds, severities of the tissue's non-idealities), each through `telefmg selftest --press`'s
own code on `sim://?scenario=selftest&hw=...` (virtual time as fast as possible).
`python bench/selftest_bands.py N_FAULTY N_HEALTHY SEED [-v]` draws another set (make bench: 200 100 44)."""

from __future__ import annotations

import sys
from collections import Counter
from multiprocessing import Pool

import numpy as np

USERS = ("train", "user1", "user2", "user3", "user4")


def _band(case: tuple[int, str, str, float]) -> dict:
    import telefmg
    from telefmg.selftest import run_selftest

    seed, user, hw, severity = case
    url = f"sim://?scenario=selftest&realtime=0&minutes=2&seed={seed}&user={user}&severity={severity:.3f}&hw={hw}"
    with telefmg.open(url) as band:
        r = run_selftest(band, press=True, show=lambda s: None)
    return {
        "hw": hw,
        "passive_s": r.passive_s,
        "guided_s": r.guided_s,
        "findings": [(f.kind, sorted(f.channels), f.bank) for f in r.findings if f.fails],
    }


def _named(fault: str, findings: list) -> bool:
    kind, _, arg = fault.partition(":")
    for k, chans, bank in findings:
        if kind == "swap" and k == "swap" and sorted(map(int, arg.split("-"))) == chans:
            return True
        if kind == "stuck_bank" and k == "stuck_bank" and bank == int(arg):
            return True
        if kind == k and kind not in ("swap", "stuck_bank") and chans == [int(arg)]:
            return True
    return False


def cases(n_faulty: int, n_healthy: int, seed: int = 44) -> list[tuple[int, str, str, float]]:
    from hil_sim.hardware import random_faults

    rng = np.random.default_rng(seed)
    out = []
    for i in range(n_faulty + n_healthy):
        user = USERS[i % len(USERS)] if i % 3 else f"pop{int(rng.integers(10**6))}"
        hw = random_faults(rng, int(rng.integers(1, 4))) if i < n_faulty else ""
        out.append((1000 + i, user, hw, float(rng.uniform(0, 1))))
    return out


def measure(n_faulty: int = 200, n_healthy: int = 100, jobs: int = 2, seed: int = 44) -> dict[str, float]:
    runs = cases(n_faulty, n_healthy, seed)
    with Pool(jobs) as pool:
        results = pool.map(_band, runs, chunksize=4)
    for r in results:
        if "-v" in sys.argv:
            print(r["hw"] or "healthy", r["findings"])
    hit, total = Counter(), Counter()
    wrong = 0
    for r in results[:n_faulty]:
        faults = r["hw"].split(",")
        for f in faults:
            kind = f.partition(":")[0]
            total[kind] += 1
            hit[kind] += _named(f, r["findings"])
        wrong += sum(1 for k, c, b in r["findings"] if not any(_named(f, [(k, c, b)]) for f in faults))
    figures = {f"selftest_detect_percent_{k}": 100.0 * hit[k] / total[k] for k in sorted(total)}
    figures["selftest_detect_percent"] = 100.0 * sum(hit.values()) / max(sum(total.values()), 1)
    figures["selftest_wrong_findings"] = float(wrong)
    figures["selftest_false_alarms"] = float(sum(1 for r in results[n_faulty:] if r["findings"]))
    figures["selftest_seconds_passive"] = float(max(r["passive_s"] for r in results))
    figures["selftest_seconds_guided"] = float(results[0]["guided_s"])
    return figures


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "-v"]
    nf, nh, seed = (int(a) for a in args[:3]) if len(args) > 2 else (200, 100, 44)
    for k, v in measure(nf, nh, seed=seed).items():
        print(f"{k}: {v:.6g}")
