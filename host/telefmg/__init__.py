"""TeleFMG host driver: `telefmg.open(port)` gives a Band or Glove."""
from .device import Band, Device, Glove, HostStats, open
from .errors import ErrorCode, TeleFMGError
from .frames import Frames

__version__ = "1.0.0"
__all__ = ["Band", "Device", "Glove", "HostStats", "open", "ErrorCode", "TeleFMGError", "Frames", "__version__"]
