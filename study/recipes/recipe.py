"""What a demonstration recipe is: N demonstrations, plain or disturbed, and its names.

Light: the command line reads it without loading the simulation or torch.
"""

from __future__ import annotations

from dataclasses import dataclass

from core.errors import ConfigError
from study.seeds import DEMO_SEED
from teleop.disturbance.spec import DisturbanceSpec, parse_disturb, spec_text

RESULTS = "results"
"""Sub-folder of a recipe run holding one JSON entry per (task, recipe, method)."""


@dataclass(frozen=True)
class DemoRecipe:
    """N demonstrations, plain or disturbed."""

    demos: int = 50
    disturb: tuple[DisturbanceSpec, ...] = ()
    demo_seed: int = DEMO_SEED
    """The pool's first seed; a pool elsewhere (a second pool, 3000 on) is named by it."""

    def __post_init__(self) -> None:
        if self.demos < 2:
            raise ConfigError(f"--demos must be at least 2 (one to validate), got {self.demos}")

    @property
    def _seed_suffix(self) -> str:
        return "" if self.demo_seed == DEMO_SEED else f"-seed{self.demo_seed}"

    @property
    def kind(self) -> str:
        """The pool its demonstrations come from: ``plain`` or ``disturb-SPEC``, with
        ``-seedS`` for a pool that starts at another seed than the study's."""
        kind = "plain"
        if self.disturb:
            kind = "disturb-" + spec_text(self.disturb).replace(":", "").replace(",", "+")
        return kind + self._seed_suffix

    @property
    def name(self) -> str:
        """``demos-50``, ``disturb-approach0.0075+press0.3-50``, ``demos-seed3000-50``: the
        recipe in tables (family, then count)."""
        family = self.kind if self.disturb else "demos" + self._seed_suffix
        return f"{family}-{self.demos}"

    @staticmethod
    def parse(demos: int, disturb: str | None, demo_seed: int = DEMO_SEED) -> DemoRecipe:
        spec = parse_disturb(disturb) if disturb is not None else ()
        return DemoRecipe(demos, spec, demo_seed)
