"""The driver: bytes over any pyserial port (transport, link), requests and replies (channel, naks),
the stream of frames (reader, byte_decoding, frames, timesync), what the device reports (info), and
the devices a user holds (device, band, band_model, connect: `open(port)` gives a Band or a Glove)."""

from .band import WARMUP_FRAMES, Band, read_blob
from .band_model import AngleFrames, AngleStream
from .connect import open, open_band
from .device import Device, Glove
from .frames import Frames
from .info import RELAXED_FRAMES, RELAXED_MAX_SPREAD, Baseline, DeviceInfo, HostStats, SensorPosition

__all__ = [
    "open",
    "open_band",
    "Device",
    "Band",
    "Glove",
    "AngleFrames",
    "AngleStream",
    "Frames",
    "Baseline",
    "DeviceInfo",
    "HostStats",
    "SensorPosition",
    "RELAXED_FRAMES",
    "RELAXED_MAX_SPREAD",
    "WARMUP_FRAMES",
    "read_blob",
]
