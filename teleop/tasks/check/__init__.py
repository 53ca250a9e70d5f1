"""The conformance check of a task (``vtb tasks check``): :func:`check_task` and its settings."""

from teleop.tasks.check.conformance import check_task
from teleop.tasks.check.report import CheckConfig, CheckReport, Finding, Property, Verdict

__all__ = ["CheckConfig", "CheckReport", "Finding", "Property", "Verdict", "check_task"]
