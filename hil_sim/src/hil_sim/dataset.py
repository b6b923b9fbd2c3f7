"""Labelled emulator sessions through the full path: firmware core -> native port -> wire bytes ->
host batch decoder -> glove calibration -> HDF5 recording (the format of `telefmg record`)."""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from telefmg.driver.byte_decoding import FrameAssembler, StreamDecoder
from telefmg.driver.frames import Frames
from telefmg.driver.info import Baseline
from telefmg.errors import ErrorCode, TeleFMGError
from telefmg.hand.glove import nominal_calibration
from telefmg.protocol import BAND_CHANNELS, BAND_GRID, GLOVE_CHANNELS, GLOVE_GRID, MsgType, encode_frame
from telefmg.recording.writer import RecordingWriter

from .endpoints import Endpoint, MemoryEndpoint
from .realism import Realism
from .simulator import SimConfig, Simulator
from .users import get_user

__all__ = ["generate_dataset", "run_session"]

BASELINE_AT_S, BASELINE_FRAMES = 2.0, 100


class _HostSide:
    """One device's byte stream read the way the driver reads it (telefmg.driver.byte_decoding), in virtual time."""

    def __init__(self, n: int, grid_shape: tuple[int, int], t0_epoch: float) -> None:
        self.decoder = StreamDecoder(n)
        self.assembler = FrameAssembler(grid_shape, t0_epoch=t0_epoch)
        self.n = n
        self.parts: list[Frames] = []

    def feed(self, data: bytes) -> None:
        d = self.decoder.feed(data)
        for m in d.messages:
            if m.type == MsgType.BASELINE:
                self.assembler.add_baseline(Baseline.from_message(m))
            elif m.type == MsgType.NAK:
                raise TeleFMGError(ErrorCode.NAK, f"emulated device refused a command: {m.fields}")
        if len(d.batch):
            self.parts.append(self.assembler.build(d.batch)[0])

    @property
    def baselines(self) -> dict[int, Any]:
        return {b.id: (b.mean, b.spread) for b in self.assembler.baselines.values() if b.valid}

    def frames(self) -> Frames:
        return Frames.concat(self.parts, self.n, self.assembler.grid_shape)


def _memory(endpoint: Endpoint) -> MemoryEndpoint:
    assert isinstance(endpoint, MemoryEndpoint)  # link="memory": bytes in and out without a port
    return endpoint


def run_session(
    user: str,
    seed: int,
    minutes: float,
    rate_hz: int = 40,
    scenario: str = "protocol",
    severity: float | None = None,
    effects: dict[str, float] | None = None,
    replay: str = "",
) -> tuple[Frames, Frames, np.ndarray, dict[int, Any]]:
    """One session in fast mode; returns (band Frames, glove Frames, true angles at band frames, baselines).
    effects: strengths set by name over the severity's (realism.EFFECTS), e.g. a drift switched off."""
    cfg = SimConfig(
        user=user,
        seed=seed,
        scenario=scenario,
        minutes=minutes,
        realtime=False,
        link="memory",
        severity=severity,
        effects=dict(effects or {}),
        replay=replay,
    )
    sim = Simulator(cfg)
    links = {name: _memory(d.endpoint) for name, d in sim.devices.items()}
    for link in links.values():
        link.inbox.append(encode_frame(MsgType.START, {"rate_hz": rate_hz, "oversampling": 4}))
    t0 = time.time()
    board = sim.devices["band"].board  # a replay's own device, where it is not the 28-sensor band
    band_shape = (BAND_CHANNELS, BAND_GRID) if board is None else (board.n, (board.rows, board.cols))
    hosts = {"band": _HostSide(*band_shape, t0), "glove": _HostSide(GLOVE_CHANNELS, GLOVE_GRID, t0)}
    end = min(sim.scenario.duration_s, minutes * 60.0) if replay else sim.scenario.duration_s
    t, step, captured = 0.0, 0.5, False
    while t < end:
        t = min(t + step, end)
        if not captured and t >= BASELINE_AT_S:
            links["band"].inbox.append(
                encode_frame(MsgType.CAPTURE_BASELINE, {"frames": BASELINE_FRAMES, "max_spread": 400})
            )
            captured = True
        sim.step(t)
        for name, link in links.items():
            hosts[name].feed(bytes(link.outbox))
            link.outbox.clear()
    bf, gf = hosts["band"].frames(), hosts["glove"].frames()
    truth = sim.scenario.sample(bf.t_device_us / 1e6).angles.astype(np.float32)
    sim.stop()
    return bf, gf, truth, hosts["band"].baselines


def generate_dataset(
    out_dir: str | Path,
    user: str,
    sessions: int,
    minutes: float,
    rate_hz: int = 40,
    scenario: str = "protocol",
    seed: int = 0,
    force: bool = False,
    progress: bool = False,
    severity: float | None = None,
    jobs: int = 1,
    effects: dict[str, float] | None = None,
) -> Path:
    """One HDF5 file of `sessions` sessions of one user; `jobs` > 1 runs sessions in worker processes
    (written in order as they finish in order); `effects` as run_session's, kept with the data."""
    if sessions < 1 or minutes <= 0:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "--sessions must be >= 1 and --minutes > 0")
    effects = dict(effects or {})
    try:  # the strengths behind this data, kept with it
        realism = Realism.at(severity, **effects).as_dict()
    except ValueError as e:
        raise TeleFMGError(ErrorCode.BAD_ARGUMENT, str(e)) from None
    u = get_user(user)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{user}.h5"
    if path.exists() and not force:
        raise TeleFMGError(ErrorCode.FILE_EXISTS, f"{path} exists; pass --force to overwrite")
    cal = nominal_calibration()
    user_meta = {
        "name": u.name,
        "forearm_length_cm": u.forearm_length_cm,
        "lower_circumference_cm": u.lower_circumference_cm,
        "upper_circumference_cm": u.upper_circumference_cm,
    }
    args = [(user, seed * 1000 + s, minutes, rate_hz, scenario, severity, effects) for s in range(sessions)]
    pool = ProcessPoolExecutor(min(jobs, sessions), mp_context=get_context("spawn")) if jobs > 1 else None
    try:
        results = pool.map(_session, args) if pool else map(_session, args)
        t_start = time.perf_counter()
        for s, result in enumerate(results):
            _write_session(path, s, result, force, user_meta, realism, rate_hz, cal, scenario, seed)
            if progress:
                print(
                    f"  {user} session {s + 1}/{sessions}: {len(result[0])} frames, "
                    f"{time.perf_counter() - t_start:.1f} s",
                    file=sys.stderr,
                )
    finally:
        if pool:
            pool.shutdown(cancel_futures=True)
    return path


def _write_session(
    path: Path,
    s: int,
    result: tuple[Frames, Frames, np.ndarray, dict[int, Any]],
    force: bool,
    user_meta: dict[str, Any],
    realism: dict[str, Any],
    rate_hz: int,
    cal: Any,
    scenario: str,
    seed: int,
) -> None:
    bf, gf, truth, baselines = result
    glove_angles = cal.apply(gf.raw)
    labels = np.stack([np.interp(bf.t_device_us, gf.t_device_us, glove_angles[:, j]) for j in range(10)], 1)
    with RecordingWriter(
        path,
        append=s > 0,
        force=force and s == 0,
        user=user_meta,
        band_info={
            "n": BAND_CHANNELS,
            "grid_rows": BAND_GRID[0],
            "grid_cols": BAND_GRID[1],
            "emulated": True,
            "realism": realism,
        },
        glove_info={"n": GLOVE_CHANNELS},
        rate_hz=rate_hz,
        glove_calibration=cal.to_json(),
        notes=f"hil_sim scenario={scenario} seed={seed * 1000 + s} severity={realism['severity']:g}",
        with_true_angles=True,
    ) as w:
        for bid, (mean, spread) in baselines.items():
            w.write_baseline(bid, mean, spread)
        w.write_frames("band", bf)
        w.write_frames("glove", gf, glove_angles)
        w.write_labels(labels.astype(np.float32), truth)


def _session(args: tuple[Any, ...]) -> tuple[Frames, Frames, np.ndarray, dict[int, Any]]:
    return run_session(*args)
