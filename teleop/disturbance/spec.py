"""What ``--disturb SPEC[,SPEC...]`` asks for: a family of injected disturbance and its amplitude.

Disturbed demonstrations (DART, Laskey et al. 2017): the follower executes the operator's
desired command plus a seeded, bounded disturbance; the label stays the operator's command.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from enum import StrEnum

from core.errors import ConfigError


class Family(StrEnum):
    """Where and how the follower is pushed off the operator's command."""

    APPROACH = "approach"
    """A slowly varying lateral tool offset while approaching (amplitude: its standard
    deviation per axis, m); it eases out once the operator feels the contact."""
    CONTACT = "contact"
    """Lateral pulses while in contact (amplitude: the pulses' standard deviation, m)."""
    PRESS = "press"
    """During a press, the commanded depth is eased back by this fraction for 0.2-0.6 s."""


@dataclass(frozen=True)
class Bound:
    """The allowed amplitudes of one family: above 0, at most ``largest``."""

    largest: float
    unit: str

    def describe(self) -> str:
        return f"0 < amplitude <= {self.largest:g} {self.unit}"


BOUNDS: dict[Family, Bound] = {
    Family.APPROACH: Bound(0.015, "m"),
    Family.CONTACT: Bound(0.008, "m"),
    Family.PRESS: Bound(0.5, "(fraction of the press depth)"),
}
"""Chosen so that no disturbance can trip the safety reflex (tested at the largest amplitude of
each family on every task): at the tool's 400-1100 N/m the largest lateral offsets add at most
about 15 N. Easing a press back lowers the force, but the operator pushes on meanwhile and the
force returns above its level when the window ends: the ease-back is also capped at
``PRESS_CAP`` m."""
PRESS_CAP = 0.015
"""m, the most a press is eased back (about 15 N at the tool's stiffness)."""


def allowed() -> str:
    """The families and their ranges, for messages."""
    return "; ".join(
        f"{family.value}:AMPLITUDE with {BOUNDS[family].describe()}" for family in Family
    )


@dataclass(frozen=True)
class DisturbanceSpec:
    """One family with its amplitude (m, or a fraction for ``press``)."""

    family: Family
    amplitude: float

    def __post_init__(self) -> None:
        _require_in_range(self.family, self.amplitude, repr(self.amplitude))

    @property
    def text(self) -> str:
        """The canonical SPEC (stored with the recording, and in a recipe's name): the
        amplitude as the shortest text that reads back as the same float, so two specs print
        alike exactly when they compare equal."""
        return f"{self.family.value}:{self.amplitude!r}"


AMPLITUDE = re.compile(r"[-+]?((\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?|nan|inf(inity)?)", re.I)
"""An amplitude as a person writes it: a sign, digits with an optional point and exponent (or
nan or inf, refused as out of range). Python's ``float`` also reads ``1_0e-3``: refused."""


def _require_in_range(family: Family, amplitude: float, given: str) -> None:
    bound = BOUNDS[family]
    if not (math.isfinite(amplitude) and 0.0 < amplitude <= bound.largest):
        raise ConfigError(
            f"--disturb {family.value}:{given}: out of range; "
            f"{family.value} takes {bound.describe()}"
        )


def parse_disturb(text: str) -> tuple[DisturbanceSpec, ...]:
    """``FAMILY:AMPLITUDE[,FAMILY:AMPLITUDE...]``, each family at most once, in the canonical
    order (:class:`Family`'s), whatever the order given: the same disturbance written in
    another order or spelling is the same recording, pool and recipe."""
    specs: list[DisturbanceSpec] = []
    for part in text.split(","):
        name, sep, value = part.strip().partition(":")
        if not sep:
            raise ConfigError(f"--disturb {text!r}: {part!r} is not FAMILY:AMPLITUDE; {allowed()}")
        try:
            family = Family(name)
        except ValueError:
            raise ConfigError(
                f"--disturb {text!r}: unknown family {name!r}; known: {allowed()}"
            ) from None
        if not AMPLITUDE.fullmatch(value.strip()):
            raise ConfigError(
                f"--disturb {text!r}: amplitude {value!r} is not a number; {allowed()}"
            )
        amplitude = float(value)
        if any(s.family is family for s in specs):
            raise ConfigError(f"--disturb {text!r}: {family.value} given twice")
        _require_in_range(family, amplitude, value.strip())
        specs.append(DisturbanceSpec(family, amplitude))
    order = list(Family)
    return tuple(sorted(specs, key=lambda s: order.index(s.family)))


def spec_text(specs: tuple[DisturbanceSpec, ...]) -> str:
    """The canonical SPEC of several families ("" for none), in :class:`Family`'s order."""
    order = list(Family)
    return ",".join(s.text for s in sorted(specs, key=lambda s: order.index(s.family)))
