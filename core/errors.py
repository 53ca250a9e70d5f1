"""The one error hierarchy of VT-Bridge Studio.

Every layer raises these, so the command line can print one clear line and exit non-zero.
Messages that reject a name list the allowed values.
"""

from __future__ import annotations

import errno
import math
import signal
from collections.abc import Iterable
from pathlib import Path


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


class OutputWriteError(VtbError):
    """An output could not be written (a full disk, no permission); nothing partial is left
    that looks finished."""

    def __init__(self, path: object, problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: cannot write ({problem})")

    @staticmethod
    def of(path: object, exc: OSError) -> OutputWriteError:
        return OutputWriteError(path, os_error_text(exc))


def os_error_text(exc: OSError) -> str:
    """What went wrong, in a few words; a full disk said plainly."""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return "no space left on device"
    return exc.strerror or str(exc)


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM. A ``KeyboardInterrupt``, so cleanup written for Ctrl-C runs for both;
    ``detail`` says what was kept (``vtb`` prints it and exits 128 + the signal number)."""

    def __init__(self, signum: int = signal.SIGINT, detail: str = "") -> None:
        super().__init__(detail)
        self.signum = int(signum)
        self.detail = detail

    @property
    def exit_code(self) -> int:
        return 128 + self.signum

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name

    @staticmethod
    def of(exc: KeyboardInterrupt, detail: str) -> Interrupted:
        """The same interruption (SIGINT for a bare KeyboardInterrupt) with ``detail``."""
        return Interrupted(getattr(exc, "signum", signal.SIGINT), detail)


def require_positive(flag: str, value: float) -> None:
    """Counts, steps, batch sizes, rates and durations: finite and above 0."""
    if not (isinstance(value, int) or math.isfinite(value)) or value <= 0:
        raise ConfigError(f"{flag} must be a positive number, got {value}")


def require_seed(flag: str, value: int) -> None:
    if value < 0:
        raise ConfigError(f"{flag} must be 0 or more, got {value}")


def require_output(
    flag: str, path: str | Path, *, may_exist: bool = False, folder: bool = False
) -> Path:
    """An output path whose parent folder exists; it must not exist unless ``may_exist``
    (then, with ``folder``, it must be a folder)."""
    path = Path(path)
    parent = path.parent
    if not parent.exists():
        raise ConfigError(f"{flag} {path}: no folder {parent} (create it first)")
    if not parent.is_dir():
        raise ConfigError(f"{flag} {path}: {parent} is a file, not a folder")
    if path.exists() and not may_exist:
        raise OutputExistsError(path)
    if folder and path.exists() and not path.is_dir():
        raise ConfigError(f"{flag} {path}: a file, not a folder")
    return path
