"""Inference on the host: the shipped models and how a `--model` names one (assets), what a model says
of itself and whether it fits the device (metadata), the runners that step it frame by frame (runners),
how a model adapts to each donning (adaptations, donning, film, drift_tracker), and a live stream of a
band through a runner with its latency (live). onnxruntime and numpy only, never torch."""

from .adaptations import ADAPTATIONS, Adaptation, adaptation, adaptation_of
from .assets import default_model_path, model_file, shipped_models
from .metadata import CALIBRATION_FRESH_MIN, check_against_device, load_model, stale_calibration_note
from .runners import Runner, StepRunner, WindowRunner, make_runner

__all__ = [
    "ADAPTATIONS",
    "Adaptation",
    "adaptation",
    "adaptation_of",
    "default_model_path",
    "model_file",
    "shipped_models",
    "CALIBRATION_FRESH_MIN",
    "check_against_device",
    "load_model",
    "stale_calibration_note",
    "Runner",
    "StepRunner",
    "WindowRunner",
    "make_runner",
]
