"""What a demonstration recipe is: N demonstrations, plain or disturbed, and its names.

Light: the command line reads it without loading the simulation or torch.
"""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import ConfigError
from teleop.disturbance.spec import DisturbanceSpec, parse_disturb, spec_text

RESULTS = "results"
"""Sub-folder of a recipe run holding one JSON entry per (task, recipe, method)."""


@dataclass(frozen=True)
class DemoRecipe:
    """N demonstrations, plain or disturbed."""

    demos: int = 50
    disturb: tuple[DisturbanceSpec, ...] = ()

    def __post_init__(self) -> None:
        if self.demos < 2:
            raise ConfigError(f"--demos must be at least 2 (one to validate), got {self.demos}")

    @property
    def kind(self) -> str:
        """The pool its demonstrations come from: ``plain`` or ``disturb-SPEC``."""
        if not self.disturb:
            return "plain"
        return "disturb-" + spec_text(self.disturb).replace(":", "").replace(",", "+")

    @property
    def name(self) -> str:
        """``demos-50``, ``disturb-approach0.0075+press0.3-50``: the recipe in tables."""
        return f"{'demos' if not self.disturb else self.kind}-{self.demos}"

    @staticmethod
    def parse(demos: int, disturb: str | None) -> DemoRecipe:
        return DemoRecipe(demos, parse_disturb(disturb) if disturb is not None else ())
