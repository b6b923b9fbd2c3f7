"""A hand-built band's wiring faults (`sim://?hw=...`), each as the circuit really fails.

    open:CH          the FSR's lead is broken: no current, the input reads its 4.7 kOhm pull-down (0 V),
                     exactly like an unpressed sensor
    short:CH         the FSR's two leads touch (a solder bridge, a crushed tail): 0 Ohm, the input reads
                     the rail whenever the sensor's bank is powered
    swap:A-B         sensors A and B are soldered to each other's places: each channel reads the other
    stuck_bank:B     bank B's MOSFET conducts whatever its gate says (gate floating, drain-source short):
                     bank B's sensors are powered all the time, so each input reads both sensors of its
                     pair in parallel while the other bank is selected, and bank B's with every bank off
    noisy:CH         a loose crimp or broken shield: each sample carries 15 mV rms of its own noise
    intermittent:CH  a crimp that opens and closes: open stretches (1.5 a second, 120 ms on average)
                     during which the sensor reads as open

Channels are the wire's (grid row x 7 + column); a kind may repeat (`open:3,open:9`). The sensor
faults act on the divider voltages the forearm computes; `stuck_bank` and `noisy` live in the
circuit, so the native core's HAL and the QEMU feed model them (native_hal.cpp, qemu.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .forearm import NODE_CAP_F, R_DIVIDER, VREF

__all__ = ["HardwareFaults", "HardwareState", "KINDS", "NOISY_V_RMS", "bank_volts"]

N_CHANNELS, N_BANKS, N_INPUTS = 28, 2, 14
NOISY_V_RMS = 0.015
INTERMITTENT_RATE_HZ, INTERMITTENT_MEAN_S, INTERMITTENT_MIN_S = 1.5, 0.12, 0.025
SHORT_OHM = 1.0  # the bridge plus the MOSFET's on-resistance
KINDS = {
    "open": "open:CH, a broken FSR lead (reads as unpressed)",
    "short": "short:CH, the FSR's leads touching (reads the rail while its bank is on)",
    "swap": "swap:A-B, two sensors soldered to each other's places",
    "stuck_bank": "stuck_bank:B, bank B's MOSFET always on (B is 0 or 1)",
    "noisy": "noisy:CH, 15 mV rms of noise on every sample",
    "intermittent": "intermittent:CH, a crimp that opens for stretches",
}
HELP = "comma-separated faults, e.g. open:5,short:12,swap:3-17,stuck_bank:1,noisy:20,intermittent:7 (channels 0..27)"


def _bad(item: str, why: str) -> TeleFMGError:
    return TeleFMGError(ErrorCode.BAD_ARGUMENT, f"sim:// hw fault {item!r}: {why}; hw is {HELP}")


def _channel(item: str, text: str) -> int:
    if not text.isdigit() or not 0 <= int(text) < N_CHANNELS:
        raise _bad(item, f"{text!r} is not a channel 0..{N_CHANNELS - 1}")
    return int(text)


@dataclass(frozen=True)
class HardwareFaults:
    open: tuple[int, ...] = ()
    short: tuple[int, ...] = ()
    swap: tuple[tuple[int, int], ...] = ()
    stuck_bank: int | None = None
    noisy: tuple[int, ...] = ()
    intermittent: tuple[int, ...] = ()

    @classmethod
    def parse(cls, spec: str) -> HardwareFaults:
        kinds: dict[str, list[Any]] = {k: [] for k in KINDS}
        for item in (s.strip() for s in spec.split(",")):
            if not item:
                continue
            kind, sep, arg = item.partition(":")
            if kind not in KINDS or not sep:
                raise _bad(item, f"unknown kind; known: {', '.join(KINDS)}")
            if kind == "swap":
                a, dash, b = arg.partition("-")
                pair = (_channel(item, a), _channel(item, b)) if dash else None
                if pair is None or pair[0] == pair[1]:
                    raise _bad(item, "a swap names two different channels, A-B")
                kinds[kind].append(tuple(sorted(pair)))
            elif kind == "stuck_bank":
                if arg not in ("0", "1") or kinds[kind]:
                    raise _bad(item, "one stuck bank, 0 or 1")
                kinds[kind].append(int(arg))
            else:
                kinds[kind].append(_channel(item, arg))
        used: list[int] = [c for k in ("open", "short", "noisy", "intermittent") for c in kinds[k]]
        used += [c for pair in kinds["swap"] for c in pair]
        twice = sorted({c for c in used if used.count(c) > 1})
        if twice:
            raise _bad(spec, f"channel(s) {twice} carry two faults; give each channel at most one")
        return cls(
            open=tuple(kinds["open"]),
            short=tuple(kinds["short"]),
            swap=tuple(kinds["swap"]),
            stuck_bank=kinds["stuck_bank"][0] if kinds["stuck_bank"] else None,
            noisy=tuple(kinds["noisy"]),
            intermittent=tuple(kinds["intermittent"]),
        )

    def __bool__(self) -> bool:
        return bool(self.open or self.short or self.swap or self.noisy or self.intermittent) or (
            self.stuck_bank is not None
        )

    def read_noise_v(self) -> np.ndarray:
        noise = np.zeros(N_CHANNELS)
        noise[list(self.noisy)] = NOISY_V_RMS
        return noise


@dataclass
class HardwareState:
    """The faults of one session: the intermittent contacts' open stretches drawn from the seed."""

    faults: HardwareFaults
    seed: int = 0
    _open_until: dict[int, list[tuple[float, float]]] = field(default_factory=dict)
    _drawn_to: float = 0.0

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng([self.seed, 44])
        self._open_until = {c: [] for c in self.faults.intermittent}

    def _draw(self, t_end: float) -> None:
        while self._drawn_to < t_end:
            t0 = self._drawn_to
            self._drawn_to = t0 + 1.0
            for c in self.faults.intermittent:
                starts = np.sort(self._rng.uniform(t0, t0 + 1.0, self._rng.poisson(INTERMITTENT_RATE_HZ)))
                lengths = np.maximum(self._rng.exponential(INTERMITTENT_MEAN_S, len(starts)), INTERMITTENT_MIN_S)
                self._open_until[c] += list(zip(starts.tolist(), (starts + lengths).tolist()))

    def contact_open(self, channel: int, t: np.ndarray) -> np.ndarray:
        self._draw(float(np.max(t)) + 1.0 if len(t) else 0.0)
        out = np.zeros(len(t), bool)
        for a, b in self._open_until.get(channel, []):
            out |= (t >= a) & (t < b)
        return out

    def apply(self, volts: np.ndarray, tau_us: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(T, 28) divider volts and node tau at times t -> the same as the faulty band presents them."""
        if not self.faults:
            return volts, tau_us
        v, tau = volts.copy(), tau_us.copy()
        open_tau = R_DIVIDER * NODE_CAP_F * 1e6
        for a, b in self.faults.swap:
            v[:, [a, b]], tau[:, [a, b]] = v[:, [b, a]], tau[:, [b, a]]
        for c in self.faults.open:
            v[:, c], tau[:, c] = 0.0, open_tau
        for c in self.faults.short:
            v[:, c] = VREF * R_DIVIDER / (R_DIVIDER + SHORT_OHM)
            tau[:, c] = SHORT_OHM * NODE_CAP_F * 1e6
        for c in self.faults.intermittent:
            gone = self.contact_open(c, t)
            v[gone, c], tau[gone, c] = 0.0, open_tau
        return v, tau


def bank_volts(volts: np.ndarray, bank: int | None, stuck_bank: int | None) -> np.ndarray:
    """(28,) divider volts -> (14,) what each analog input sees with `bank` powered (None: every bank
    off), a stuck bank's sensors in parallel: the conductances add on the one pull-down."""
    rows = np.arange(N_INPUTS) // 7
    cols = np.arange(N_INPUTS) % 7
    powered = [b for b in {bank, stuck_bank} if b is not None]
    g = np.zeros(N_INPUTS)
    for b in powered:
        vb = np.minimum(volts[(b * 2 + rows) * 7 + cols], VREF - 1e-6)
        g += vb / (R_DIVIDER * (VREF - vb))
    return VREF * g * R_DIVIDER / (1 + g * R_DIVIDER)


def random_faults(rng: np.random.Generator, count: int) -> str:
    """A hw= spec of `count` faults of random kinds on distinct channels (at most one stuck bank)."""
    free = list(rng.permutation(N_CHANNELS))
    items: list[str] = []
    kinds = [k for k in KINDS]
    while len(items) < count:
        kind = str(rng.choice(kinds))
        if kind == "stuck_bank":
            kinds.remove(kind)
            items.append(f"stuck_bank:{int(rng.integers(N_BANKS))}")
        elif kind == "swap":
            a, b = int(free.pop()), int(free.pop())
            items.append(f"swap:{a}-{b}")
        else:
            items.append(f"{kind}:{int(free.pop())}")
    return ",".join(items)
