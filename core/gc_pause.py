"""Pause Python's cyclic garbage collector while a reader builds many small objects."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def gc_paused() -> Iterator[None]:
    """Reading an episode makes tens of thousands of records and decoded messages, none of them
    in a reference cycle; each allocation burst triggers a collection that scans them all and
    frees nothing (about a quarter of ``vtb inspect``'s time on a recording, measured by
    ``benchmarks/inspect_episodes.py``). Reference counting still frees everything as usual;
    the collector resumes, as it was, when the block ends."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
