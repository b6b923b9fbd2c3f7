"""TeleFMG host driver: `telefmg.open(port)` gives a Band or Glove."""

from telefmg.driver import Band, Device, Glove, open
from telefmg.driver.frames import Frames
from telefmg.driver.info import Baseline, DeviceInfo, HostStats, SensorPosition
from telefmg.errors import ErrorCode, TeleFMGError

__version__ = "1.0.0"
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
