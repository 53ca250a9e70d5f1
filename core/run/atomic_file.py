"""Write a file whole or not at all: a temporary file beside it, then a rename.

A reader (or a crash, a kill, a full disk) never sees half a file under the final name.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from safetensors import SafetensorError

from core.errors import OutputWriteError


def write_failure(path: Path, exc: BaseException) -> OutputWriteError | None:
    """The one-line error for a failed write (an OSError, or safetensors' own error, which
    wraps the OS's: a full disk is "os error 28"); None for anything else."""
    if isinstance(exc, OSError):
        return OutputWriteError.of(path, exc)
    if isinstance(exc, SafetensorError):
        text = str(exc)
        full = "os error 28" in text or "No space left" in text
        return OutputWriteError(path, "no space left on device" if full else text)
    return None


def temporary_beside(path: Path) -> Path:
    """A hidden name in the same folder (the rename stays on one file system)."""
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Replace ``path`` by ``text``; on failure (ENOSPC, ...) the old file, if any, stays."""
    path = Path(path)
    tmp = temporary_beside(path)
    try:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as exc:  # an interrupt too: no temporary file left behind
        tmp.unlink(missing_ok=True)
        failure = write_failure(path, exc)
        if failure is not None:
            raise failure from None
        raise
    return path


def write_json_atomic(path: str | Path, data: object) -> Path:
    return write_text_atomic(path, json.dumps(data, indent=1))
