"""The one error hierarchy of VT-Bridge Studio.

Every layer raises these, so the command line can print one clear line and exit non-zero.
Messages that reject a name list the allowed values.
"""

from __future__ import annotations

from collections.abc import Iterable


class VtbError(Exception):
    """Base class of every error the studio raises on purpose."""


class UnknownNameError(VtbError, KeyError):
    """A name (task, backbone, channel, ...) that is not registered."""

    def __init__(self, kind: str, name: str, allowed: Iterable[str]) -> None:
        self.kind = kind
        self.name = name
        self.allowed = sorted(allowed)
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(self.allowed) or '(none)'}")

    def __str__(self) -> str:  # KeyError would quote the message
        return self.args[0]


class DuplicateNameError(VtbError):
    """A registry was asked to register a name twice."""


class ConfigError(VtbError, ValueError):
    """A configuration value is out of its allowed range or has the wrong shape."""


class InputFileError(VtbError):
    """An input file is missing, corrupt, truncated or holds invalid data."""

    def __init__(self, path: object, problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


class OutputExistsError(VtbError):
    """An output path already exists and the command does not overwrite."""

    def __init__(self, path: object) -> None:
        self.path = str(path)
        super().__init__(f"{self.path}: output already exists; choose another path or remove it")


class SimulationError(VtbError):
    """The simulation diverged (NaN or runaway state)."""
