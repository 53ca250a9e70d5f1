"""The one error hierarchy of VT-Bridge Studio.

Every layer raises these, so the command line can print one clear line and exit non-zero.
Messages that reject a name list the allowed values.
"""

from __future__ import annotations

import errno
import math
import os
import re
import signal
from collections.abc import Iterable
from pathlib import Path

from core.output_parents import make_parents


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


class PluginError(VtbError):
    """A task from an installed package or a ``module:Class`` that cannot be loaded or does
    not meet the task interface; the message names the task and what is wrong."""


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

    def __init__(self, path: object, what: str = "output already exists") -> None:
        self.path = str(path)
        super().__init__(f"{self.path}: {what}; choose another path or remove it")


class EmptyInputError(VtbError):
    """The input holds nothing to work on: a residual set of correction episodes in which no
    sample is kept (no frame corrected, and ``--passive-weight 0``)."""


class SimulationError(VtbError):
    """The simulation diverged (NaN or runaway state)."""


class HelperProcessError(VtbError):
    """A helper process of a data-parallel training (``core.run.data_parallel``) failed to
    start or stopped during the training."""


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


PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.+-]*")
"""A name that goes into file names and tables: letters, digits and ``_ . + -``, not first."""


def require_plain_name(flag: str, value: str) -> None:
    """A name given on the command line that becomes part of file names (a method's)."""
    if not PLAIN_NAME.fullmatch(value):
        raise ConfigError(
            f"{flag} {value!r}: not a plain name (letters, digits and _ . + -, "
            "starting with a letter or digit)"
        )


def require_output(
    flag: str, path: str | Path, *, may_exist: bool = False, folder: bool = False
) -> Path:
    """An output path; it must not exist unless ``may_exist`` (then, with ``folder``, it must
    be a folder). Missing folders above it are made (none may be a file); a refusal later in
    the command takes them back while empty (:mod:`core.output_parents`)."""
    path = Path(path)
    for above in path.parents:
        if above.exists():
            if not above.is_dir():
                raise ConfigError(f"{flag} {path}: {above} is a file, not a folder")
            break
    if path.exists() and not may_exist:
        raise OutputExistsError(path)
    if folder and path.exists() and not path.is_dir():
        raise ConfigError(f"{flag} {path}: a file, not a folder")
    require_writable(flag, path)
    make_parents(path)
    return path


def require_output_folder(flag: str, path: str | Path) -> Path:
    """An output folder that is created when missing: neither it nor a folder above may be a
    file, and the nearest that exists must accept new files (checked before any episode
    runs, so the refusal names the flag)."""
    path = Path(path)
    for p in (path, *path.parents):
        if p.exists():
            if not p.is_dir():
                where = "a file" if p == path else f"{p} is a file"
                raise ConfigError(f"{flag} {path}: {where}, not a folder")
            break
    require_writable(flag, path)
    return path


def require_writable(flag: str, path: str | Path) -> None:
    """The folder an output is written in (``path`` when it is an existing folder, else the
    nearest folder above that exists) accepts new files: checked before any work, so a
    read-only or foreign folder is refused by flag rather than after the first trial."""
    path = Path(path)
    where = next(p for p in (path, *path.parents) if p.exists() or p == Path(p.anchor))
    if where == path and not path.is_dir():
        where = path.parent
    if not os.access(where, os.W_OK | os.X_OK):
        raise ConfigError(f"{flag} {path}: cannot write in {where} (read-only or no permission)")
