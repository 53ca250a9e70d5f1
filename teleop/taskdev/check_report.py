"""What the conformance check tests, how it is set, and what it found."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

from core.errors import ConfigError, require_seed


class Property(StrEnum):
    """The properties a task is held to, in the order they are checked."""

    BUILDS = "builds-and-steps"
    """The scene builds, compiles and steps through a whole episode on every seed."""
    OPERATOR = "operator-succeeds"
    """The scripted operator's plan succeeds (strict) on at least ``min_success`` of the seeds."""
    PLAN_VISIBLE = "plan-sees-only-visible"
    """The plan is the same when the hidden values under it change; no name is both."""
    VARIATION_MATTERS = "variation-matters"
    """A replay of one seed's leader trajectory succeeds clearly less often than the operator."""
    STRICT_LOOSE = "strict-implies-loose"
    """At every sample and in the final verdict."""
    CUE = "cue-in-range-and-monotone"
    """The completion cue stays in 0..1, and never falls where the task says it is monotone."""
    REPEATABLE = "same-recording-twice"
    """One seed run twice gives the same sample stream, bit for bit."""


class Verdict(StrEnum):
    PASS = "pass"
    FAIL = "fail"
    SKIP = "skip"
    """Not judged: too few seeds, or a property the task does not claim."""


@dataclass(frozen=True)
class CheckConfig:
    """How hard the check looks. The defaults run in about 10 s a task on one core."""

    seeds: int = 10
    """Episodes of the operator (and the number of seeds every property is tried on)."""
    first_seed: int = 200000
    """Seeds ``first_seed .. first_seed + seeds - 1`` (the validation range)."""
    min_success: float = 0.9
    """Least share of seeds the operator must succeed on (strict)."""
    replay_margin: float = 0.3
    """The replay's success rate must be at least this much below the operator's."""
    min_replays: int = 4
    """Fewer replay episodes than this (``seeds - 1``) leave the replay property unjudged."""

    def __post_init__(self) -> None:
        if self.seeds < 1:
            raise ConfigError(f"--seeds must be at least 1, got {self.seeds}")
        require_seed("--seed", self.first_seed)
        if not 0.0 < self.min_success <= 1.0:
            raise ConfigError(f"min_success must be in (0, 1], got {self.min_success}")

    @property
    def seed_list(self) -> list[int]:
        return [self.first_seed + i for i in range(self.seeds)]


@dataclass(frozen=True)
class Finding:
    """One property's verdict; ``seed`` names the seed a failure happened on (None: over all)."""

    prop: Property
    verdict: Verdict
    detail: str
    seed: int | None = None

    def line(self) -> str:
        where = f" seed {self.seed}" if self.seed is not None else ""
        return f"{self.verdict.upper()} {self.prop}{where}: {self.detail}"


@dataclass(frozen=True)
class CheckReport:
    task: str
    config: CheckConfig
    findings: tuple[Finding, ...] = field(default_factory=tuple)

    @property
    def failures(self) -> tuple[Finding, ...]:
        return tuple(f for f in self.findings if f.verdict is Verdict.FAIL)

    @property
    def passed(self) -> bool:
        return not self.failures

    def failed(self, prop: Property) -> bool:
        return any(f.prop is prop for f in self.failures)

    def verdict(self, prop: Property) -> Verdict:
        """FAIL if any finding of ``prop`` failed, else PASS or SKIP as found."""
        found = [f.verdict for f in self.findings if f.prop is prop]
        if Verdict.FAIL in found:
            return Verdict.FAIL
        return Verdict.PASS if Verdict.PASS in found else Verdict.SKIP
