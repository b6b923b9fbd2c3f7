"""The human hand as the glove labels it: joint and finger names (joints), named poses and the prompts
(poses), minimum-jerk moves between poses (minjerk), and the glove's counts-to-degrees calibration
(glove)."""

from .glove import GloveCalibration, nominal_calibration
from .joints import FINGERS, JOINT_LIMITS_DEG, JOINT_NAMES, JOINT_UNITS
from .minjerk import min_jerk_path
from .poses import GESTURES, GRASPS, REFERENCE_POSES, pose

__all__ = [
    "FINGERS",
    "JOINT_NAMES",
    "JOINT_UNITS",
    "JOINT_LIMITS_DEG",
    "GESTURES",
    "GRASPS",
    "REFERENCE_POSES",
    "pose",
    "min_jerk_path",
    "GloveCalibration",
    "nominal_calibration",
]
