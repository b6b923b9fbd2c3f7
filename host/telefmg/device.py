"""Band and Glove: handshake, commands, a background reader, loss accounting, reconnect.

Lifecycle (BrainFlow-like): `dev = telefmg.open(port)` (handshake) -> `dev.start(rate)` ->
`dev.read(n)` / `for f in dev.frames()` -> `dev.stop()` -> `dev.close()`; or use `with`.
"""
from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass, field

import numpy as np
import serial

from .errors import ErrorCode, TeleFMGError
from .frames import FrameRing, Frames
from .protocol import (SUPPORTED_PROTOCOL_VERSIONS, DeviceKind, Flag, Message, MsgType, NakCode,
                       encode_frame)
from .protocol.batch import decode_data_frames
from .timesync import ClockSync, Unwrapper
from .transport import open_serial, parse_sim_url

__all__ = ["Device", "Band", "Glove", "open", "DeviceInfo", "HostStats"]

COALESCE_S = 0.05  # reader batching unless low_latency (infer, teleop): 20 wake-ups a second
_SIMS: dict = {}  # sim:// options -> [Simulator, users]
_SIMS_LOCK = threading.Lock()


@dataclass
class DeviceInfo:
    fields: dict

    def __getattr__(self, name):
        try:
            return self.fields[name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def kind(self) -> str:
        return DeviceKind(self.fields["device_kind"]).name.lower()

    @property
    def grid_shape(self) -> tuple[int, int]:
        return (self.fields["grid_rows"], self.fields["grid_cols"])

    def as_dict(self) -> dict:
        from .protocol.wire import LinkKind
        d = dict(self.fields)
        d["device_kind"] = self.kind
        d["link"] = LinkKind(d["link"]).name.lower()
        d["grid_shape"] = list(self.grid_shape)
        d["firmware_version"] = f"{d.pop('fw_major')}.{d.pop('fw_minor')}.{d.pop('fw_patch')}"
        d["sensor_map"] = [dict(channel=i, **s) for i, s in enumerate(d.pop("sensors"))]
        return d


@dataclass
class HostStats:
    frames: int = 0
    bytes: int = 0
    crc_errors: int = 0          # corrupt frames of any kind (CRC, COBS, length)
    sequence_gaps: int = 0       # gaps seen in DATA sequence numbers
    frames_lost: int = 0         # frames missing from the sequence and not reported by the device
    device_dropped: int = 0      # frames the device reported it dropped (link full, overruns)
    resyncs: int = 0             # times the decoder had to skip to the next delimiter
    reconnects: int = 0
    host_overwritten: int = 0    # frames discarded because the caller did not read fast enough
    gaps: list = field(default_factory=list)  # (t_start, t_end) of disconnections

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _nak_reason(m: Message) -> str:
    code = m["code"]
    try:
        name = NakCode(code).name.lower()
    except ValueError:
        name = f"code {code}"
    detail = m["detail"]
    if code == NakCode.RATE_EXCEEDS_LINK:
        return f"rate exceeds the link's budget; the highest rate that fits is {detail} Hz"
    if code == NakCode.BASELINE_MOVED:
        return (f"the arm moved during capture: channel {detail >> 16} spread {detail & 0xFFFF} counts; "
                "relax the arm and try again, or raise max_spread")
    if code == NakCode.OUT_OF_RANGE:
        return f"value out of range (limit {detail})"
    return name


class Device:
    """One band or glove on one port. Thread-safe for one caller plus the internal reader."""

    def __init__(self, port: str, *, timeout: float = 2.0, reconnect: bool = True, buffer_s: float = 120.0,
                 low_latency: bool = False) -> None:
        self.port_url, self.timeout, self.reconnect_enabled = port, timeout, reconnect
        self.low_latency = low_latency
        self._sim = None
        self._ser = self._open_port(port)
        self.stats = HostStats()
        self._replies: queue.Queue[Message] = queue.Queue()
        self._buf = bytearray()
        self._write_lock = threading.Lock()
        self._unwrap_seq, self._unwrap_t = Unwrapper(), Unwrapper()
        self._clock = ClockSync()
        self._last_seq: int | None = None
        self.baselines: dict[int, np.ndarray] = {}
        self.rate_hz: int | None = None
        self.logs: list[str] = []
        self._closing = threading.Event()
        self._listeners: list = []
        self._baseline_asked_at = -1e9
        self._reader: threading.Thread | None = None
        self._connected = True
        try:
            self.info = self._handshake()
        except BaseException:
            self._close_port()
            raise
        n = self.info.n
        self._ring = FrameRing(max(1024, int(buffer_s * 1000)), n, self.info.grid_shape)
        self._reader = threading.Thread(target=self._read_loop, name=f"telefmg-reader-{port}", daemon=True)
        self._reader.start()

    # ---- port ----
    def _open_port(self, port: str):
        if port.startswith("sim://"):
            return self._open_sim(port)
        return open_serial(port)

    def _open_sim(self, url: str):
        try:
            from hil_sim.runner import SimConfig, Simulator
        except ImportError:
            raise TeleFMGError(ErrorCode.MISSING_EXTRA,
                               "sim:// needs the emulator: pip install -e hil_sim (see README)") from None
        o = parse_sim_url(url)
        which = o.pop("device", "band")
        if which not in ("band", "glove"):
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "sim:// device must be band or glove")
        # Band and glove URLs with the same options share one emulator, so they see the same hand.
        key = tuple(sorted(o.items()))
        with _SIMS_LOCK:
            entry = _SIMS.get(key)
            if entry is None or entry[0].error is not None or entry[0]._stop.is_set():
                try:
                    cfg = SimConfig(user=o.get("user", "train"), seed=int(o.get("seed", 0)),
                                    scenario=o.get("scenario", "protocol"), minutes=float(o.get("minutes", 600)),
                                    realtime=o.get("realtime", "1") not in ("0", "false"),
                                    faults=o.get("faults", ""), glove_faults=o.get("glove_faults", ""))
                except ValueError as e:
                    raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"bad sim:// option: {e}") from None
                entry = [Simulator(cfg).start(), 0]
                _SIMS[key] = entry
            entry[1] += 1
        self._sim, self._sim_key = entry[0], key
        self.sim_port = self._sim.port(which)
        return open_serial(self.sim_port)

    def _close_port(self) -> None:
        try:
            self._ser.close()
        except Exception:
            pass
        if self._sim is not None:
            with _SIMS_LOCK:
                entry = _SIMS.get(self._sim_key)
                if entry is not None:
                    entry[1] -= 1
                    if entry[1] <= 0:
                        del _SIMS[self._sim_key]
                        self._sim.stop()
            self._sim = None

    @property
    def simulator(self):
        return self._sim

    # ---- commands ----
    def _send(self, msg_type: MsgType, fields: dict | None = None) -> None:
        data = encode_frame(msg_type, fields)
        with self._write_lock:
            try:
                self._ser.write(data)
                self._ser.flush()
            except (serial.SerialException, OSError) as e:
                if self.reconnect_enabled and threading.current_thread() is not self._reader:
                    raise TeleFMGError(ErrorCode.DISCONNECTED, f"port {self.port_url} went away: {e}") from None
                raise

    def _wait(self, pred, timeout: float) -> Message:
        deadline = time.monotonic() + timeout
        pending = []
        try:
            while True:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TeleFMGError(ErrorCode.TIMEOUT, f"no reply from the device on {self.port_url} "
                                       f"within {timeout:.1f} s; is it a TeleFMG band or glove?")
                if self._reader is None or threading.current_thread() is self._reader:
                    self._pump_once()
                    try:
                        m = self._replies.get_nowait()
                    except queue.Empty:
                        continue
                else:
                    try:
                        m = self._replies.get(timeout=min(left, 0.1))
                    except queue.Empty:
                        continue
                if pred(m):
                    return m
                pending.append(m)
        finally:
            for m in pending:
                if m.type not in (MsgType.ACK, MsgType.NAK):
                    self._replies.put(m)

    def _request(self, msg_type: MsgType, fields: dict | None = None, reply: MsgType | None = None,
                 timeout: float | None = None, retries: int = 0) -> Message:
        """Send a command; return its reply (the given type, or its ACK). Raises on NAK."""
        timeout = self.timeout if timeout is None else timeout
        for attempt in range(retries + 1):
            self._send(msg_type, fields)

            def match(m: Message) -> bool:
                if m.type in (MsgType.ACK, MsgType.NAK) and m["cmd_type"] == msg_type:
                    return True
                return reply is not None and m.type == reply
            try:
                m = self._wait(match, timeout)
            except TeleFMGError:
                if attempt == retries:
                    raise
                continue
            if m.type == MsgType.NAK:
                code = ErrorCode.RATE_REFUSED if m["code"] == NakCode.RATE_EXCEEDS_LINK else ErrorCode.NAK
                err = TeleFMGError(code, f"device refused {msg_type.name}: {_nak_reason(m)}")
                err.nak = m
                raise err
            return m
        raise AssertionError("unreachable")

    def _handshake(self) -> DeviceInfo:
        self._request(MsgType.PING, {"token": 0x7E1EF0}, timeout=max(self.timeout, 1.5), retries=2)
        info = DeviceInfo(self._request(MsgType.GET_INFO, reply=MsgType.INFO).fields)
        if info.protocol_version not in SUPPORTED_PROTOCOL_VERSIONS:
            raise TeleFMGError(ErrorCode.PROTOCOL_VERSION,
                               f"device speaks protocol v{info.protocol_version}, this driver speaks "
                               f"v{', v'.join(map(str, SUPPORTED_PROTOCOL_VERSIONS))}; update the "
                               f"{'driver (pip install -U telefmg)' if info.protocol_version > max(SUPPORTED_PROTOCOL_VERSIONS) else 'firmware (make flash)'}")
        b = self._request(MsgType.GET_BASELINE, reply=MsgType.BASELINE)
        self._store_baseline(b)
        return info

    def ping(self, token: int = 1) -> float:
        t = time.perf_counter()
        self._request(MsgType.PING, {"token": token})
        return time.perf_counter() - t

    def start(self, rate_hz: int | None = None, oversampling: int = 0) -> int:
        rate = int(rate_hz or self.info.rate_default)
        ack = self._request(MsgType.START, {"rate_hz": rate, "oversampling": oversampling})
        self.rate_hz = ack["value"]
        return self.rate_hz

    def stop(self) -> None:
        self._request(MsgType.STOP)
        self.rate_hz = None

    def capture_baseline(self, frames: int = 100, max_spread: int = 80, timeout: float | None = None) -> np.ndarray:
        """Relaxed-arm baseline over `frames` scans; raises TeleFMGError(BASELINE_REFUSED) if the arm moved."""
        rate = self.rate_hz or self.info.rate_default
        timeout = timeout or (frames / rate + 3.0)
        self._send(MsgType.CAPTURE_BASELINE, {"frames": frames, "max_spread": max_spread})

        def match(m: Message) -> bool:
            return m.type == MsgType.BASELINE or (m.type == MsgType.NAK and m["cmd_type"] == MsgType.CAPTURE_BASELINE)
        m = self._wait(match, timeout)
        if m.type == MsgType.NAK:
            code = ErrorCode.BASELINE_REFUSED if m["code"] == NakCode.BASELINE_MOVED else ErrorCode.NAK
            raise TeleFMGError(code, f"baseline refused: {_nak_reason(m)}")
        self._store_baseline(m)
        return self.baselines[m["id"]]

    def get_baseline(self) -> dict:
        m = self._request(MsgType.GET_BASELINE, reply=MsgType.BASELINE)
        self._store_baseline(m)
        return dict(m.fields)

    def clear_baseline(self) -> None:
        self._request(MsgType.CLEAR_BASELINE)

    def set_settle_us(self, us: int) -> None:
        self._request(MsgType.SET_SETTLE_US, {"settle_us": us})

    def device_stats(self) -> dict:
        return dict(self._request(MsgType.GET_STATS, reply=MsgType.STATS).fields)

    def reset_stats(self) -> None:
        self._request(MsgType.RESET_STATS)

    def _store_baseline(self, m: Message) -> None:
        self.baseline_id = m["id"]
        self.baseline_valid = bool(m["valid"])
        self.baseline_spread = np.array(m["spread"], np.float32)
        self.baselines[m["id"]] = np.array(m["mean"], np.float32) if m["valid"] else np.zeros(m["n"], np.float32)

    # ---- reading ----
    def _pump_once(self) -> None:
        try:
            data = self._ser.read(max(1, self._ser.in_waiting))  # blocks for the first byte (timeout)
            if data and not self.low_latency and self._reader is not None \
                    and threading.current_thread() is self._reader:
                time.sleep(COALESCE_S)  # fewer wake-ups, bigger numpy batches
                data += self._ser.read(self._ser.in_waiting)
        except (serial.SerialException, OSError, TypeError, AttributeError):
            raise ConnectionError("port lost")
        if data:
            self._ingest(data, time.time())

    def _ingest(self, data: bytes, t_arrival: float) -> None:
        self.stats.bytes += len(data)
        self._buf += data
        batch, others, corrupt, tail = decode_data_frames(bytes(self._buf), self.info.n if hasattr(self, "info") else 28)
        del self._buf[:tail]
        if corrupt:
            self.stats.crc_errors += corrupt
            self.stats.resyncs += corrupt
        for m in others:
            if m.type == MsgType.LOG:
                self.logs.append(m["text"])
            elif m.type == MsgType.BASELINE:
                self._store_baseline(m)
                self._replies.put(m)
            else:
                self._replies.put(m)
        if len(batch) and hasattr(self, "_ring"):
            self._push_data(batch, t_arrival)

    def _push_data(self, b, t_arrival: float) -> None:
        seq = self._unwrap_seq(b.seq)
        t_us = self._unwrap_t(b.t_us)
        prev = np.concatenate([[seq[0] - 1 if self._last_seq is None else self._last_seq], seq[:-1]])
        gap = seq - prev - 1
        gap_mask = gap > 0
        if gap_mask.any():
            self.stats.sequence_gaps += int(gap_mask.sum())
            reported = b.dropped.astype(np.int64)
            self.stats.frames_lost += int(np.maximum(gap - reported, 0)[gap_mask].sum())
        self.stats.device_dropped += int(b.dropped.sum())
        self._last_seq = int(seq[-1])
        self.stats.frames += len(seq)
        arrival = np.full(len(seq), t_arrival)
        dev_s = t_us / 1e6
        self._clock.update(dev_s, arrival)
        t_host = self._clock.to_host(dev_s)
        t_host = np.where(np.isnan(t_host), arrival, np.minimum(t_host, arrival))
        cal = b.raw.astype(np.float32)
        ids = b.baseline_id
        for bid in ((int(ids[0]),) if ids.min() == ids.max() else np.unique(ids)):
            base = self.baselines.get(int(bid))
            if base is None:
                now = time.monotonic()
                if now - self._baseline_asked_at > 0.5:  # missed a BASELINE message: fetch it, once
                    self._baseline_asked_at = now       # per half second, not once per batch
                    self._send(MsgType.GET_BASELINE)
                base = self.baselines.get(self.baseline_id, np.zeros(b.raw.shape[1], np.float32))
            sel = ids == bid
            applied = (b.flags[sel] & Flag.BASELINE_APPLIED) != 0
            cal[sel] -= np.where(applied[:, None], base[None, :], 0.0)
        frames = Frames(seq, t_us, t_host, arrival, b.flags, ids, b.raw, cal, self.info.grid_shape)
        if self._listeners:
            for fn in self._listeners:
                fn(frames)  # in the reader thread, right after decoding: the low-latency path
        else:
            self._ring.push(frames)
        self.stats.host_overwritten = self._ring.overwritten

    def _read_loop(self) -> None:
        while not self._closing.is_set():
            try:
                self._pump_once()
            except ConnectionError:
                if self._closing.is_set():
                    return
                if not self.reconnect_enabled:
                    self._connected = False
                    return
                self._reconnect()
            except TeleFMGError:
                continue

    def _reconnect(self) -> None:
        t_lost = time.time()
        self._connected = False
        try:
            self._ser.close()
        except Exception:
            pass
        delay = 0.05
        while not self._closing.is_set():
            time.sleep(delay)
            delay = min(delay * 2, 2.0)
            try:
                self._ser = open_serial(self.sim_port if self._sim is not None else self.port_url)
                self._buf.clear()
                self.info = self._handshake()
                if self.rate_hz:
                    self._request(MsgType.START, {"rate_hz": self.rate_hz, "oversampling": 0})
            except (TeleFMGError, serial.SerialException, OSError, ConnectionError):
                try:
                    self._ser.close()
                except Exception:
                    pass
                continue
            self._unwrap_seq.reset()
            self._unwrap_t.reset()
            self._clock.reset()
            self._last_seq = None
            self.stats.reconnects += 1
            self.stats.gaps.append((t_lost, time.time()))
            self._connected = True
            return

    @property
    def connected(self) -> bool:
        return self._connected

    def read(self, n: int, timeout: float | None = None) -> Frames:
        """Block until n frames are available (or timeout), return up to n, oldest first."""
        deadline = None if timeout is None else time.monotonic() + timeout
        with self._ring.cond:
            while len(self._ring) < n:
                left = None if deadline is None else deadline - time.monotonic()
                if left is not None and left <= 0:
                    break
                self._ring.cond.wait(0.1 if left is None else min(left, 0.1))
        return self._ring.pop(n)

    def add_listener(self, fn) -> None:
        """fn(frames) is called from the reader thread for every decoded batch, instead of buffering.
        Keep it short: it delays the next read."""
        self._listeners.append(fn)

    def remove_listener(self, fn) -> None:
        self._listeners.remove(fn)

    def read_available(self) -> Frames:
        return self._ring.pop(len(self._ring))

    def frames(self, timeout: float | None = None):
        """Iterator of single frames (dicts of numpy rows) until stopped or timeout with no data."""
        while True:
            batch = self.read(1, timeout=timeout)
            if len(batch) == 0:
                return
            rest = self.read_available()
            for part in (batch, rest):
                for i in range(len(part)):
                    yield part.row(i)

    __iter__ = frames

    def close(self) -> None:
        if self._closing.is_set():
            return
        self._closing.set()
        try:
            if self.rate_hz:
                self._send(MsgType.STOP)
        except Exception:
            pass
        if self._reader is not None:
            self._reader.join(timeout=2)
        self._close_port()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class Band(Device):
    """The 28-sensor FMG band."""


class Glove(Device):
    """The 10-channel data glove (flex sensors on MCP, potentiometers on PIP)."""


def open(port: str, **kwargs) -> Device:  # noqa: A001 - mirrors serial/io naming
    """Open a band or glove on any pyserial URL, device path or sim:// URL; returns Band or Glove."""
    dev = Device(port, **kwargs)
    dev.__class__ = Glove if dev.info.kind == "glove" else Band
    return dev
