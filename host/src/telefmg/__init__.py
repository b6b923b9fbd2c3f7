"""TeleFMG host driver: `telefmg.open(port)` gives a Band or Glove.

Rooms: protocol (the wire contract), driver (ports, link, channel, stream, devices), recording (HDF5
files, the recorder, LSL), hand (joints, poses, the glove's calibration), inference (ONNX runners and
the donning adaptations), cli (the command line, on top); errors, figures, progress and subcommand
beside them for every room."""

from importlib import metadata

from telefmg.driver import Band, Device, Glove, open
from telefmg.driver.frames import Frames
from telefmg.driver.info import Baseline, DeviceInfo, HostStats, SensorPosition
from telefmg.errors import ErrorCode, TeleFMGError

try:  # the one release number (VERSION), as the installed package carries it
    __version__ = metadata.version("telefmg")
except metadata.PackageNotFoundError:  # imported from a source tree that was never installed
    __version__ = "0+unknown"
__all__ = [
    "Band",
    "Baseline",
    "Device",
    "DeviceInfo",
    "ErrorCode",
    "Frames",
    "Glove",
    "HostStats",
    "SensorPosition",
    "TeleFMGError",
    "__version__",
    "open",
]
