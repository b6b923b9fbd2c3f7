"""MuJoCo, loaded once for the sink, the hand models and the task worlds: picks the offscreen GL backend
(MUJOCO_GL, osmesa by default) and, when its library is missing, simulates without rendering and says
what the pictures need."""

from __future__ import annotations

import ctypes.util
import os

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["load_mujoco", "renderer"]


_GL_LIBRARIES = {"osmesa": ("OSMesa", "libosmesa6"), "egl": ("EGL", "libegl1")}
_offscreen_missing: str | None = None  # why pictures cannot be made here, once found out
SHADOW_MAP_MAX = 1024  # texels a side; the pictures are at most a few hundred pixels


def renderer(mj, model, height: int, width: int):
    """An offscreen renderer, or a clear error naming what to install."""
    if _offscreen_missing is not None:
        raise TeleFMGError(ErrorCode.MISSING_EXTRA, f"cannot render pictures: {_offscreen_missing}")
    # the hand models ask for a 4096 shadow map: software OpenGL (osmesa) spends 3x the frame on it,
    # and a picture this small shows no difference from 1024
    model.vis.quality.shadowsize = min(int(model.vis.quality.shadowsize), SHADOW_MAP_MAX)
    return mj.Renderer(model, height, width)


def _loads(library: str) -> bool:
    name = ctypes.util.find_library(library)
    try:
        return name is not None and ctypes.CDLL(name) is not None
    except OSError:  # listed by ldconfig but not there, or broken
        return False


def load_mujoco():
    global _offscreen_missing
    backend = os.environ.setdefault("MUJOCO_GL", "osmesa").lower()
    library, package = _GL_LIBRARIES.get(backend, (None, None))
    if library is not None and not _loads(library):
        # MuJoCo would fail on import; simulate without a renderer and say what the pictures need.
        os.environ["MUJOCO_GL"] = "disable"
        _offscreen_missing = f"no {library} library for MUJOCO_GL={backend}: apt-get install {package}" + (
            " (or set MUJOCO_GL=egl)" if backend == "osmesa" else ""
        )
    try:
        import mujoco
    except ImportError:
        raise TeleFMGError(
            ErrorCode.MISSING_EXTRA, "the MuJoCo sink needs MuJoCo: pip install telefmg-teleop (it depends on mujoco)"
        ) from None
    return mujoco
