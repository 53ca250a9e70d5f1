"""The one registry of study methods, filled here and only here (no import side effects).

A new method is one module (its policy builder, its run and how the study trains it) and one
entry below, besides its name in :class:`MethodName`. Light: the builders load torch and the
simulation when called.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator

from core.errors import DuplicateNameError, UnknownNameError
from study.methods.backbone import BACKBONE, FORCE_BACKBONE
from study.methods.entry import Method
from study.methods.expert_at_contact import EXPERT_AT_CONTACT
from study.methods.names import MethodName
from study.methods.privileged_residual import PRIVILEGED
from study.methods.vla_touch_refiner import REFINER
from study.methods.vt_bridge import CHUNK_FORCE, CORRECTIONS, VT_BRIDGE, VT_BRIDGE_EXECUTED


class MethodRegistry:
    """Methods by name, in the order given (the tables' and the study's order)."""

    def __init__(self, entries: Iterable[Method]) -> None:
        self._entries: dict[str, Method] = {}
        for entry in entries:
            if entry.name in self._entries:
                raise DuplicateNameError(f"method {entry.name!r} is already registered")
            self._entries[entry.name] = entry

    def __getitem__(self, name: str) -> Method:
        try:
            return self._entries[name]
        except KeyError:
            raise UnknownNameError("method", name, self._entries) from None

    def __contains__(self, name: object) -> bool:
        return name in self._entries

    def __iter__(self) -> Iterator[Method]:
        return iter(self._entries.values())

    def names(self) -> tuple[MethodName, ...]:
        return tuple(entry.name for entry in self)


METHODS = MethodRegistry(
    [
        BACKBONE,
        VT_BRIDGE,
        VT_BRIDGE_EXECUTED,
        REFINER,
        PRIVILEGED,
        EXPERT_AT_CONTACT,
        FORCE_BACKBONE,
        CORRECTIONS,
        CHUNK_FORCE,
    ]
)
STUDY_METHODS = tuple(m.name for m in METHODS if m.in_study)
"""``vtb benchmark``'s methods, evaluated per task in this order; privileged-residual,
expert-at-contact and force-backbone are the bounds and the tactile baseline."""
DEFAULT_METHODS = tuple(m.name for m in METHODS if m.in_study and m.by_default)
"""Run unless others are named: vt-bridge+corrections (the correction loop) is optional."""
