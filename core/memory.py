"""Whether an allocation a setting asks for fits in this machine's memory, checked before any
work so that a huge size is refused by name instead of failing (or swapping) mid-run."""

from __future__ import annotations

import os

from core.errors import ConfigError


def available_bytes() -> int:
    """bytes of memory available to a new allocation (``MemAvailable``; free pages where the
    kernel does not say)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def human_bytes(n: float) -> str:
    """``n`` bytes in binary units: 512 B, 3.0 KiB, ..., 5.8 TiB."""
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if n < 1024 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError("unreachable")


def require_fits(setting: str, nbytes: int) -> None:
    """Refuse ``setting`` when the ``nbytes`` it needs exceed the memory available now."""
    free = available_bytes()
    if nbytes > free:
        raise ConfigError(
            f"{setting} needs {nbytes} bytes ({human_bytes(nbytes)}), more than the "
            f"{human_bytes(free)} of memory available"
        )
