"""The band's self-test: DIAG's passive reads, the guided prompts, and a verdict per sensor with the
place to put a probe (docs/HARDWARE.md)."""

from .findings import Finding, Guided, Passive, Report
from .run import run_selftest
from .timeline import guided_seconds, guided_steps
from .verdicts import judge

__all__ = ["run_selftest", "guided_seconds", "guided_steps", "Finding", "Guided", "Passive", "Report", "judge"]
