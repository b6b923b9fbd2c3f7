"""What a device reports about itself (INFO, BASELINE) and what the host counts, as typed dataclasses."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from telefmg.protocol import DeviceKind, LinkKind, Message

__all__ = ["Baseline", "DeviceInfo", "HostStats", "SensorPosition", "RELAXED_FRAMES", "RELAXED_MAX_SPREAD"]

# The relaxed-arm baseline every command captures: 100 scans (2.5 s at 40 Hz), refused when a channel
# moves more than 80 counts peak to peak. A relaxed arm on an FSR-400 behind the 4.7 kOhm divider moves
# about 10 counts (12-bit ADC noise, sd ~2) plus pulse and breathing, a few % of the contact force, i.e.
# about 20 counts at mid-scale (~700 counts per unit of log force there); 80 counts is an 11 % change of
# force, and a finger's flexion moves the cells over it by hundreds.
RELAXED_FRAMES = 100
RELAXED_MAX_SPREAD = 80


@dataclass(frozen=True)
class SensorPosition:
    """Where channel i sits: which bank powers it, which analog input reads it, its grid cell."""

    bank: int
    input: int
    row: int
    col: int


@dataclass(frozen=True)
class DeviceInfo:
    protocol_version: int
    firmware_version: tuple[int, int, int]
    device_kind: DeviceKind
    link: LinkKind
    link_bytes_per_s: int
    rate_min: int
    rate_max: int
    rate_default: int
    rate_link_max: int
    rate_current: int
    settle_us: int
    oversampling: int
    grid_rows: int
    grid_cols: int
    n: int
    sensors: tuple[SensorPosition, ...]
    model_id: int = 0  # the band's own model (0: none; protocol v2)
    model_capacity: int = 0  # bytes of model it can take over the wire (0: none)
    output: int = 1  # Output bits: what it sends each frame

    @classmethod
    def from_message(cls, m: Message) -> DeviceInfo:
        f = m.fields
        try:
            kind, link = DeviceKind(f["device_kind"]), LinkKind(f["link"])
        except ValueError as e:
            raise ValueError(f"device reports an unknown kind or link: {e}") from None
        scalars = {k: f[k] for k in cls.__dataclass_fields__ if k in f and k not in ("device_kind", "link", "sensors")}
        return cls(
            **scalars,
            firmware_version=(f["fw_major"], f["fw_minor"], f["fw_patch"]),
            device_kind=kind,
            link=link,
            sensors=tuple(SensorPosition(**s) for s in f["sensors"]),
        )

    @property
    def kind(self) -> str:
        """'band' or 'glove'."""
        return self.device_kind.name.lower()

    @property
    def grid_shape(self) -> tuple[int, int]:
        return (self.grid_rows, self.grid_cols)

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: names for enums, 'x.y.z' for the firmware, the sensor map with channel numbers."""
        d = asdict(self)
        d["device_kind"] = self.kind
        d["link"] = self.link.name.lower()
        d["firmware_version"] = ".".join(map(str, self.firmware_version))
        d["grid_shape"] = list(self.grid_shape)
        d["sensor_map"] = [dict(channel=i, **asdict(s)) for i, s in enumerate(self.sensors)]
        del d["sensors"]
        return d


@dataclass(frozen=True)
class Baseline:
    """A relaxed-arm baseline as the device holds it; calibrated = raw - mean where flagged."""

    id: int
    frames: int
    valid: bool
    mean: np.ndarray
    spread: np.ndarray

    @classmethod
    def from_message(cls, m: Message) -> Baseline:
        n = m["n"]
        mean = np.array(m["mean"], np.float32) if m["valid"] else np.zeros(n, np.float32)
        return cls(m["id"], m["frames"], bool(m["valid"]), mean, np.array(m["spread"], np.float32))


@dataclass
class HostStats:
    frames: int = 0
    bytes: int = 0
    crc_errors: int = 0  # corrupt frames of any kind (CRC, COBS, length)
    sequence_gaps: int = 0  # gaps seen in DATA sequence numbers
    frames_lost: int = 0  # frames missing from the sequence and not reported by the device
    device_dropped: int = 0  # frames the device reported it dropped (link full, overruns)
    resyncs: int = 0  # times the decoder had to skip to the next delimiter
    reconnects: int = 0
    host_overwritten: int = 0  # frames discarded because the caller did not read fast enough
    gaps: list[Any] = field(default_factory=list)  # (t_start, t_end) of disconnections

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)
