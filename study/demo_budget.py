"""Room on the disk for a study's or a recipe's demonstrations, checked before the first is
recorded (their seeds are checked by :class:`study.study_config.StudyConfig`)."""

from __future__ import annotations

from pathlib import Path

from core.disk import require_room

DEMO_BYTES_AT_LEAST = 15 * 1024**2
"""bytes a 224x224 demonstration takes at the least: the recorder writes 1.55-1.94 MB a
simulated second (``docs/performance.md``) and a scripted demonstration lasts 10 s or more.
A lower bound, so only a count that cannot fit is refused."""


def require_demo_room(flag: str, demos: int, tasks: int, out: Path) -> None:
    """``demos`` demonstrations a task for ``tasks`` tasks under ``out`` fit on its disk."""
    require_room(f"{flag} {demos}", out, demos * tasks * DEMO_BYTES_AT_LEAST)
