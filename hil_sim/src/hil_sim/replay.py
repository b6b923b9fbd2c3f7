"""A recording played back through the firmware core (`sim://?replay=FILE.h5`): its raw counts drive the
virtual ADC, so baseline capture, framing, link faults, START/STOP, the band's own model and every host
command run on the recorded signals.

Each scan reads the frame recorded nearest that moment of the session, counted from the band's first
streamed scan (`speed` scales the clock): the recorded counts as exact divider voltages, settled, so a
stream at the recording's rate re-records the same counts bit for bit. Before the first scan the
first frame is held. The glove replays its own recorded counts on its own clock, from its own first streamed
scan (so band and glove each re-record frame for frame, started together or not). A
session whose frames have gaps (sequence numbers that jump) says where, and the band's DATA frames
scanned inside a gap are dropped on the link (GapDropper), so the host sees the recording's gaps
again, where they were (the counts on either side are held through them). At the end: `loop=1`
starts again, otherwise the last frame is held and `ended` says so (telefmg sim prints it).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.protocol import ADC_MAX, GLOVE_CHANNELS, MAX_CHANNELS, MsgType
from telefmg.protocol.framing import FrameStatus, classify

from .board_shape import BoardShape
from .faults import WholeBlocks
from .forearm import VREF
from .hand_state import HandState

__all__ = ["Recorded", "Replay", "ReplayClock", "ReplayMotion", "ReplayPhysics", "GapDropper", "load_replay"]

SETTLED_TAU_US = 0.01  # a replayed count is the settled voltage, whatever the scan's settle time


@dataclass(frozen=True)
class Recorded:
    t_s: np.ndarray  # (N,) s from the stream's first frame
    raw: np.ndarray  # (N, n) counts
    seq: np.ndarray

    @cached_property
    def half_period_s(self) -> float:
        return 0.5 * float(np.median(np.diff(self.t_s))) if len(self.t_s) > 1 else 0.0

    @property
    def length_s(self) -> float:
        """To its last frame and one period on (one 40 Hz period for a single frame)."""
        return float(self.t_s[-1]) + (2 * self.half_period_s if len(self.t_s) > 1 else 0.025)


def _bad(path: str, why: str) -> TeleFMGError:
    return TeleFMGError(ErrorCode.BAD_FILE, f"sim:// replay {path}: {why}")


@dataclass(frozen=True)
class Replay:
    band: Recorded
    glove: Recorded | None
    angles: np.ndarray | None  # the label angles at band frames
    rate_hz: float
    board: BoardShape | None  # the device it came from, where that is not the 28-sensor band


def load_replay(path: str, session: str = "") -> Replay:
    """One session of a recording, as the emulator replays it."""
    from telefmg.recording.reader import list_sessions, load_session, load_stream, open_recording

    p = Path(path).expanduser()
    if not p.is_file():
        raise _bad(path, "no such file (a TeleFMG recording, docs/RECORDING.md)")
    with open_recording(p) as f:
        names = list_sessions(f)
        name = session or (names[0] if names else "")
        if name not in names:
            raise _bad(path, f"no session {name!r}; it holds {', '.join(names) or 'none'}")
        s = load_session(f, name)
        glove = load_stream(f, name, "glove")
    raw = np.asarray(s["raw"])
    if raw.ndim != 2 or not len(raw):
        raise _bad(path, f"{name} holds no band frames")
    try:
        board = BoardShape.of_recording(s["band_info"], raw.shape[1], float(s["rate_hz"]))
    except ValueError as e:
        raise _bad(path, f"{name}: {e}; the emulator replays boards of up to {MAX_CHANNELS} cells") from None
    counts = raw.astype(np.uint16)
    if not np.array_equal(counts, raw):
        lo, hi = float(np.nanmin(raw)), float(np.nanmax(raw))
        raise _bad(
            path,
            f"{name}'s band values ({lo:g}..{hi:g}) are not 12-bit ADC counts, which the replay's ADC reads; "
            f"replay a session the band recorded, or import counts (0..{ADC_MAX})",
        )
    t_dev = np.asarray(s["t_device_us"], np.int64)
    # each device on its own clock (its scans' exact times), from its first frame
    band = Recorded((t_dev - t_dev[0]) / 1e6, counts, np.asarray(s["seq"], np.int64))
    glove_rec = None
    if glove is not None and len(glove["raw"]) and glove["raw"].shape[1] == GLOVE_CHANNELS:
        g_dev = np.asarray(glove["t_device_us"], np.int64)
        glove_rec = Recorded((g_dev - g_dev[0]) / 1e6, glove["raw"].astype(np.uint16), glove["seq"])
    gaps = np.flatnonzero(np.diff(band.seq) > 1)
    if len(gaps):
        where = ", ".join(f"seq {band.seq[i]}..{band.seq[i + 1]}" for i in gaps[:5])
        print(
            f"replay: {name} has {len(gaps)} gap(s) in its frames ({where}); replayed as dropped frames",
            file=sys.stderr,
        )
    angles = s.get("true_angles", s.get("angles"))
    return Replay(band, glove_rec, None if angles is None else np.asarray(angles, float), float(s["rate_hz"]), board)


class ReplayClock:
    """A device's time into its recording, counted from its first streamed scan (`begin`), `speed`
    times the emulator's; before it, 0; with `loop`, round again at its end."""

    def __init__(self, length_s: float, speed: float, loop: bool) -> None:
        self.length_s, self.speed, self.loop = length_s, speed, loop
        self.started_at: float | None = None

    def begin(self, t_s: float) -> None:
        if self.started_at is None:
            self.started_at = t_s

    def session_time(self, t: np.ndarray) -> np.ndarray:
        rel = np.maximum((t - (self.started_at if self.started_at is not None else np.inf)) * self.speed, 0.0)
        rel = np.where(np.isfinite(rel), rel, 0.0)
        return np.mod(rel, self.length_s) if self.loop else rel

    def ended(self, t_s: float) -> bool:
        return not self.loop and self.started_at is not None and (t_s - self.started_at) * self.speed >= self.length_s


class ReplayMotion:
    """The session's clock (and its labels as the virtual hand), started at the band's first scan."""

    def __init__(self, band: Recorded, angles: np.ndarray | None, speed: float = 1.0, loop: bool = False) -> None:
        self.band, self.angles = band, angles
        self.clock = ReplayClock(band.length_s, speed, loop)
        self.segments = [(0.0, self.duration_s, "replay")]

    @property
    def duration_s(self) -> float:
        c = self.clock
        return 1e9 if c.loop else c.length_s / c.speed + 3600.0  # the port stays open after the end

    def begin(self, t_s: float) -> None:
        self.clock.begin(t_s)

    def session_time(self, t: np.ndarray) -> np.ndarray:
        return self.clock.session_time(t)

    def ended(self, t_s: float) -> bool:
        return self.clock.ended(t_s)

    def segment_at(self, t: float) -> str:
        return "replay ended" if self.ended(t) else "replay"

    def sample(self, t: ArrayLike) -> HandState:
        t = np.asarray(t, dtype=float)
        k = frame_at(self.band.t_s, self.session_time(t), self.band.half_period_s)
        a = self.angles[np.minimum(k, len(self.angles) - 1)] if self.angles is not None else np.zeros((len(t), 10))
        z = np.zeros(len(t))
        return HandState(t, a, np.zeros((len(t), 2)), z, z)


def frame_at(times: np.ndarray, at: np.ndarray, half_period: float) -> np.ndarray:
    """Index of the frame recorded nearest each session time (the earlier on a tie), before the first:
    the first. Nearest, not the last at or before: a clock written in rounded ms (an import's) puts a
    frame a little after the scan that should read it, and a scan would hold the one before."""
    return cast(np.ndarray, np.clip(np.searchsorted(times, at + half_period, side="left") - 1, 0, len(times) - 1))


class ReplayPhysics:
    """A device's recorded counts as the divider voltages its scans read, on `clock`: the band's is the
    session's (the motion's); the glove's is its own, from its own first streamed scan, so each device
    replays frame for frame whenever the host starts it."""

    def __init__(self, rec: Recorded, clock: ReplayClock) -> None:
        self.rec, self.clock = rec, clock

    def begin(self, t_s: float) -> None:
        self.clock.begin(t_s)

    def sensor_volts(self, h: HandState) -> tuple[np.ndarray, np.ndarray]:
        k = frame_at(self.rec.t_s, self.clock.session_time(np.asarray(h.t, float)), self.rec.half_period_s)
        volts = self.rec.raw[k].astype(np.float64) * (VREF / ADC_MAX)
        return volts, np.full(volts.shape, SETTLED_TAU_US)


class GapDropper:
    """The band's bytes with the DATA frames scanned inside the recording's gaps taken out: a frame's
    scan time (its t_us, on the emulator's clock) as session time, dropped where the recording has no
    frame between two that it has (more than half a recorded period from each)."""

    WRAP_US = 1 << 32

    def __init__(self, band: Recorded, motion: ReplayMotion) -> None:
        self.motion = motion
        half = band.half_period_s
        at = np.flatnonzero(np.diff(band.seq) > 1)
        self.windows = np.stack([band.t_s[at] + half, band.t_s[at + 1] - half], 1) if len(at) else np.zeros((0, 2))
        self._blocks = WholeBlocks()
        self.dropped = 0

    def __bool__(self) -> bool:
        return len(self.windows) > 0

    def _in_gap(self, t_us: int, now_s: float) -> bool:
        wraps = round((now_s * 1e6 - t_us) / self.WRAP_US)  # t_us wraps every 71.6 min: the nearest turn
        session = float(self.motion.session_time(np.array([(t_us + wraps * self.WRAP_US) / 1e6]))[0])
        return bool(((self.windows[:, 0] < session) & (session < self.windows[:, 1])).any())

    def process(self, data: bytes, now_s: float) -> bytes:
        """Whole frames only (a partial one waits for its delimiter), DATA in a gap left out."""
        out = bytearray()
        for block in self._blocks.feed(data):
            status, payload = classify(block)
            if status is FrameStatus.FRAME and payload[:1] == bytes([MsgType.DATA]) and len(payload) >= 9:
                if self._in_gap(int.from_bytes(payload[5:9], "little"), now_s):
                    self.dropped += 1
                    continue
            out += block + b"\x00"
        return bytes(out)
