"""What ``evaluate`` runs: a method (with its backbone and run) and the trials' settings.
Light, so that the command line reads the defaults without loading torch."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from core.errors import ConfigError, require_positive, require_seed
from study.methods.names import MethodName

if TYPE_CHECKING:
    from dataset.backbone import Backbone

TRIAL_LIMIT = 90.0
"""s, the paper's time limit per trial."""


@dataclass(frozen=True)
class MethodRun:
    """A method of the registry on a backbone, with the run it needs."""

    method: MethodName
    backbone: Backbone
    run: str | Path | None = None
    """The method's run folder (``Method.run_flag`` says which flag gives it)."""
    name: str = ""
    """The name in the tables and of the recordings (default: the method's)."""

    @property
    def table_name(self) -> str:
        return self.name or str(self.method)


@dataclass(frozen=True)
class EvalSettings:
    """Trials of one task: seeds ``seed`` .. ``seed + trials - 1``, each recorded into ``out``.

    ``workers`` > 1 runs them in that many processes. ``resume`` reads the outcome of trials
    already recorded in ``out`` instead of refusing them; with ``discard_interrupted`` too, an
    interrupted trial's ``.partial`` recording is removed and the trial run again. A run or
    backbone trained fewer steps than asked is refused unless ``allow_unfinished``.
    """

    task: str
    trials: int
    seed: int
    out: Path
    latency_ticks: int = 0
    """Backbone latency in 30 Hz ticks."""
    prefetch_ticks: int = 0
    """30 Hz ticks before a chunk's end at which the next is asked for, in a thread
    (``adapter.policy``); 0: at the end, inline."""
    max_duration: float = TRIAL_LIMIT
    """s per trial."""
    workers: int = 1
    resume: bool = False
    allow_unfinished: bool = False
    discard_interrupted: bool = False

    def check(self) -> None:
        """Refuse an out-of-range setting, naming its ``vtb eval`` flag."""
        require_positive("--trials", self.trials)
        require_seed("--seed", self.seed)
        require_positive("--workers", self.workers)
        require_positive("--limit", self.max_duration)
        if self.latency_ticks < 0:
            raise ConfigError(f"--latency must be 0 or more, got {self.latency_ticks}")
        if self.prefetch_ticks < 0:
            raise ConfigError(f"--prefetch must be 0 or more, got {self.prefetch_ticks}")
