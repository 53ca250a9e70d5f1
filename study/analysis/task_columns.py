"""Which task columns a table has: the paper's tasks in a table's order, then any other task
(one from a plugin) by name, so a fifth task gets its own column."""

from __future__ import annotations

from collections.abc import Iterable, Sequence


def task_columns(present: Iterable[str], order: Sequence[str]) -> list[str]:
    """The tasks in ``present``: those in ``order`` first, in that order, then the rest sorted."""
    found = set(present)
    return [t for t in order if t in found] + sorted(found - set(order))
