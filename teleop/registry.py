"""A small explicit registry: one per pluggable kind (tasks, backbones, ...)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from typing import TypeVar

from core.errors import DuplicateNameError, UnknownNameError

T = TypeVar("T")


class Registry[T]:
    """Maps names to factories. Entries are added explicitly, never by import side effects."""

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self._entries: dict[str, Callable[[], T]] = {}

    def register(self, name: str, factory: Callable[[], T]) -> None:
        if name in self._entries:
            raise DuplicateNameError(f"{self.kind} {name!r} is already registered")
        self._entries[name] = factory

    def create(self, name: str) -> T:
        try:
            factory = self._entries[name]
        except KeyError:
            raise UnknownNameError(self.kind, name, self._entries) from None
        return factory()

    def require(self, name: str) -> str:
        """``name`` if registered, else the error listing the options (nothing is built)."""
        if name not in self._entries:
            raise UnknownNameError(self.kind, name, self._entries)
        return name

    def names(self) -> list[str]:
        return sorted(self._entries)

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())
