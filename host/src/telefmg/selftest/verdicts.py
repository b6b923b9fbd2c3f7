"""From what each sensor did to a verdict per sensor: pure functions over the DIAG reply and the guided
stream, so the emulator's benchmark and a hardware lab's CI read the same rules.

The rules and why their numbers hold (12-bit counts, 3.3 V, 4.7 kOhm pull-downs):
- shorted: its bank alone reads >= 4070 with the hand relaxed. A sound FSR-400 stays above 250 Ohm
  (data sheet, 10 kg), at most 3,900 counts; a bridged one reads the rail. With a bank stuck on, the
  other bank's channel reads its pair in parallel: a short or a drop-out there is the pair's, and its
  own part is its reading less the pair's (the pair read alone on its bank), which the drop-outs and
  the presses then read.
- stuck bank: with every bank off an input reads its pull-down, 0 V; a bank whose MOSFET stays on
  makes >= 3 inputs read what that bank's sensor reads alone (or pressing its cells lights their pair).
- noisy: 32 single samples of a settled input span <= 8 counts on a sound Teensy 4.1 ADC; > 24, or a
  relaxed stream whose frame-to-frame steps are > 10 counts (robust s.d.), is a noise source.
- intermittent: >= 2 drop-outs within one frame to under 40 % of the level just before (>= 80 counts),
  back within 0.5 s: no tissue unloads and reloads a cell that fast; a crimp does (with a bank stuck
  on, the pair-mate in parallel keeps the drop off the floor).
- dead or open: its own press raises it < 40 counts and it is not half of a swap; without
  the presses a cell that stays <= 20 counts relaxed, closed and open is only "quiet".
- swapped: pressing A shows at B and pressing B shows at A, each > 2x what it shows at its own place
  and > 4x the band's typical rise during that press.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from telefmg.protocol import ADC_MAX

from .findings import (
    DROP_CONTEXT,
    DROP_FLOOR,
    DROP_MAX_FRAMES,
    DROP_MIN_EVENTS,
    DROP_SHARE,
    FIX,
    NOISY_P2P_COUNTS,
    NOISY_STEP_COUNTS,
    OFF_LEAK_COUNTS,
    QUIET_COUNTS,
    RAIL_MIN,
    RESPONSE_COUNTS,
    SHORT_COUNTS,
    STUCK_MIN_INPUTS,
    SWAP_RATIO,
    Finding,
    Guided,
    Passive,
    Report,
)
from .wiring import BANK_GATE_PINS, place

__all__ = ["judge", "Passive", "Guided", "Finding", "Report"]


def _where(ch: int, sensors: list[tuple[int, int]]) -> str:
    bank, analog_input = sensors[ch]
    return place(ch, bank, analog_input).where()


def _dropouts(x: np.ndarray) -> int:
    """Falls to under DROP_SHARE of the level just before (the floor, or what a pair-mate in
    parallel still gives) within one frame, and back within DROP_MAX_FRAMES."""
    events, i, n = 0, 2, len(x)
    while i < n:
        ref = float(x[i - 2 : i].min())
        low = max(DROP_FLOOR, DROP_SHARE * ref)
        if ref < DROP_CONTEXT or x[i] > low:
            i += 1
            continue
        j = i
        while j < n and x[j] <= low:
            j += 1
        if j < n - 1 and j - i <= DROP_MAX_FRAMES and x[j : j + 2].min() >= (1 - DROP_SHARE) * ref:
            events += 1
        i = j + 1
    return events


def _robust_step(x: np.ndarray) -> float:
    if len(x) < 4:
        return 0.0
    d = np.diff(x.astype(float))
    return float(1.4826 * np.median(np.abs(d - np.median(d))) / np.sqrt(2))


def judge(passive: Passive, guided: Guided | None, sensors: list[tuple[int, int]]) -> Report:
    """sensors: (bank, analog input) per channel, from INFO."""
    n = len(sensors)
    rep = Report(pressed=guided is not None and any(s.kind == "press" for s in guided.steps))
    per: dict[int, list[str]] = {c: [] for c in range(n)}

    def add(kind: str, chans: list[int], evidence: str, bank: int | None = None, fails: bool = True) -> None:
        where = (
            "; ".join(_where(c, sensors) for c in chans)
            if chans
            else f"bank {bank} gate pin {BANK_GATE_PINS[bank or 0]}"
        )
        rep.findings.append(Finding(kind, chans, where, evidence, FIX[kind], bank, fails))
        for c in chans:
            per[c].append(kind)

    # --- the ADC itself
    if passive.rail < RAIL_MIN:
        rep.findings.append(
            Finding("rail", [], "the Teensy's ADC", f"reference reads {passive.rail} of {ADC_MAX}", FIX["rail"])
        )
    # samples that span two periods of a bit must show it both set and clear, unless it is stuck
    span = int(passive.hi.max()) - int(passive.lo.min()) if len(passive.hi) else 0
    for bit in range(12):
        b = 1 << bit
        if span < 2 * b:
            continue
        if passive.bits_and & b:
            rep.findings.append(
                Finding("adc_bit", [], "the Teensy's ADC", f"bit {bit} is set in every sample", FIX["adc_bit"])
            )
        elif not (passive.bits_or & b):
            rep.findings.append(
                Finding("adc_bit", [], "the Teensy's ADC", f"bit {bit} is set in no sample", FIX["adc_bit"])
            )

    # --- a bank that stays on, then shorts and leaks
    pair = {(b, i): c for c, (b, i) in enumerate(sensors)}
    explained: set[int] = set()
    stuck: int | None = None
    leaking = [i for i in range(len(passive.off)) if passive.off[i] >= OFF_LEAK_COUNTS]

    def misfit(b: int, i: int) -> float:
        level = float(passive.level[pair[(b, i)]]) if (b, i) in pair else 0.0
        return abs(float(passive.off[i]) - level) / max(40.0, 0.15 * level)

    fits = {b: [i for i in leaking if misfit(b, i) <= 1.0] for b in (0, 1)}
    best = max((0, 1), key=lambda b: (len(fits[b]), -sum(misfit(b, i) for i in fits[b])))
    if len(fits[best]) >= STUCK_MIN_INPUTS:  # the bank whose sensors alone read what the off inputs do
        stuck = best
        explained |= set(fits[best])
        n_fit = len(fits[best])
        add(
            "stuck_bank",
            [],
            f"with every bank off {n_fit} inputs read what bank {best}'s sensors read alone",
            bank=best,
        )
    press = _press_matrix(guided) if guided is not None else None
    if stuck is None and press is not None:
        for b in (0, 1):
            lit = [
                k
                for k in range(n)
                if sensors[k][0] == b
                and (1 - b, sensors[k][1]) in pair
                and press[k, k] >= RESPONSE_COUNTS
                and press[k, pair[(1 - b, sensors[k][1])]] >= 0.5 * press[k, k]
            ]
            if len(lit) >= STUCK_MIN_INPUTS:
                stuck = b
                add(
                    "stuck_bank",
                    [],
                    f"pressing {len(lit)} of bank {b}'s cells lights their pair on the other bank",
                    bank=b,
                )
                break
    if stuck is not None:
        for c, (b, _) in enumerate(sensors):
            if b == 1 - stuck:
                per[c].append("stuck_pair")

    def echo(c: int) -> int | None:
        """With a bank stuck on, the other bank's channel also reads its pair: the pair's channel."""
        b, i = sensors[c]
        return pair.get((stuck, i)) if stuck is not None and b == 1 - stuck else None

    for c in range(n):
        e = echo(c)
        if passive.level[c] >= SHORT_COUNTS and not (e is not None and passive.level[e] >= SHORT_COUNTS):
            add("short", [c], f"reads {passive.level[c]} counts with its bank alone, hand relaxed")
    for i in range(len(passive.off)):
        if passive.off[i] >= OFF_LEAK_COUNTS and i not in explained:
            chans = [c for c, (_, inp) in enumerate(sensors) if inp == i]
            add("leak", chans, f"input reads {passive.off[i]} counts with every bank off (0 expected)", fails=True)

    # --- noise
    relax = guided.window(guided.steps[0]) if guided is not None else None
    for c in range(n):
        e = echo(c)
        if e is not None and "short" in per[e]:  # its pair, shorted and always on, holds it at the rail
            add("untested", [c], f"held at the rail by channel {e} (shorted, on the bank stuck on)", fails=False)
            continue
        if "short" in per[c]:
            continue
        p2p = int(passive.hi[c] - passive.lo[c])
        step = _robust_step(relax[:, c]) if relax is not None else 0.0
        if p2p > NOISY_P2P_COUNTS or step > NOISY_STEP_COUNTS:
            add(
                "noisy", [c], f"{passive.reads} samples span {p2p} counts; relaxed frames step {step:.0f} counts (s.d.)"
            )

    if guided is None:
        _sensor_rows(rep, per, n, sensors)
        return rep
    if stuck is not None:  # the other bank's channels read their pair too: take the pair's reading away
        own = guided.raw.astype(float).copy()
        for c in range(n):
            e = echo(c)
            if e is not None:
                own[:, c] = np.maximum(own[:, c] - guided.raw[:, e], 0.0)
        guided = Guided(guided.t, own, guided.steps)
        press = _press_matrix(guided)
    # --- drop-outs over the whole guided stream (the stuck bank's own first: the other bank echoes them)
    for c in sorted(range(n), key=lambda c: echo(c) is not None):
        e = echo(c)
        if "short" in per[c] or (e is not None and "intermittent" in per[e]):
            continue
        drops = _dropouts(guided.raw[:, c])
        if drops >= DROP_MIN_EVENTS:
            add("intermittent", [c], f"{drops} drop-outs to the floor and back within 0.5 s")

    # --- presses: swaps and dead cells; without them, quiet cells
    if press is not None:
        # a press shows at c when c rose more than twice the pressed cell's own channel (a neighbour
        # shares a press, never its whole) and clearly above the rest of the band
        shows = np.zeros((n, n), bool)
        for k in range(n):
            others = np.delete(press[k], k)
            clear = max(SWAP_RATIO * max(press[k, k], 0.0), RESPONSE_COUNTS, 4 * float(np.median(np.abs(others))))
            shows[k] = press[k] >= clear
            shows[k, k] = False
        mutual = [
            (press[a, b] + press[b, a], a, b) for a in range(n) for b in range(a + 1, n) if shows[a, b] and shows[b, a]
        ]
        done: set[int] = set()
        for _, a, b in sorted(mutual, reverse=True):  # the strongest pairs first, a channel in one swap at most
            if a not in done and b not in done:
                done |= {a, b}
                add("swap", [a, b], f"pressing cell {a} shows at channel {b} and pressing {b} at {a}")
        for k in range(n):
            e = echo(k)
            if k in done or set(per[k]) & {"short", "intermittent"} or (e is not None and "short" in per[e]):
                continue  # a channel at the rail (its own short, or its pair's through a stuck bank) cannot rise
            if press[k, k] < RESPONSE_COUNTS:  # the cells beside it share a press, never its whole
                add("open", [k], f"its press raised it {press[k, k]:.0f} counts ({RESPONSE_COUNTS} expected at least)")
    else:
        moving = [s for s in guided.steps if s.kind in ("relax", "fist", "open")]
        peak = np.max([guided.window(s).max(0) if len(guided.window(s)) else np.zeros(n) for s in moving], axis=0)
        for c in range(n):
            if not per[c] and peak[c] <= QUIET_COUNTS and passive.level[c] <= QUIET_COUNTS:
                add("quiet", [c], f"at most {peak[c]:.0f} counts relaxed, closed and open", fails=False)
    _sensor_rows(rep, per, n, sensors)
    return rep


def _press_matrix(guided: Guided) -> np.ndarray | None:
    """(cell pressed, channel): how far each channel rose during each press over the relaxed level."""
    presses = [s for s in guided.steps if s.kind == "press"]
    if not presses:
        return None
    n = guided.raw.shape[1]
    # each cell is pressed once: over all the presses a channel's median is its level unpressed (the
    # band has crept and relaxed since the first seconds, by hundreds of counts)
    during = (guided.t >= presses[0].start_s) & (guided.t < presses[-1].end_s)
    rest = np.median(guided.raw[during], axis=0) if during.any() else np.zeros(n)
    out = np.zeros((n, n))
    for s in presses:
        w = guided.window(s)
        if len(w) and s.cell is not None:
            out[s.cell] = np.percentile(w, 80, axis=0) - rest  # a drop-out in the window does not hide the press
    return out


def _sensor_rows(rep: Report, per: dict[int, list[str]], n: int, sensors: list[tuple[int, int]]) -> None:
    for c in range(n):
        bank, analog_input = sensors[c]
        p = place(c, bank, analog_input)
        kinds = per[c]
        rep.sensors.append({"channel": c, "verdict": ", ".join(kinds) if kinds else "ok", **asdict(p)})
