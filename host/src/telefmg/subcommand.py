"""Another package's `telefmg` command, run in its own process: how a package uses a package beside it
(the model tools the emulator's `sim-dataset`, the view the models' `calibrate`) without importing it.
The provider is named at the call so that tests/packaging/test_layering.py can check the edge too."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

from telefmg.errors import ErrorCode, TeleFMGError

__all__ = ["run_command", "PROVIDERS"]

# the package that registers each command run this way, and what to install for it
PROVIDERS = {"hil_sim": "telefmg-sim", "model_export": "telefmg-models"}


def run_command(
    command: str, *args: str, provider: str, timeout: float | None = None
) -> subprocess.CompletedProcess[str]:
    """`telefmg COMMAND ARGS` with this Python (its output captured), after checking that the package
    providing it is installed; TeleFMGError(MISSING_EXTRA) naming what to install otherwise."""
    if provider not in PROVIDERS:
        raise ValueError(f"unknown provider {provider!r}; known: {', '.join(PROVIDERS)}")
    if importlib.util.find_spec(provider) is None:
        raise TeleFMGError(
            ErrorCode.MISSING_EXTRA,
            f"`telefmg {command}` comes with {PROVIDERS[provider]}: pip install {PROVIDERS[provider]}",
        )
    cmd = [sys.executable, "-m", "telefmg.cli", command, *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
