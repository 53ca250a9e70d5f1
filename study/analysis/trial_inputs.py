"""Which trial recordings ``vtb diagnose`` reads: MCAP files, folders of them and
evaluation JSON files (their trials' recordings, through the typed result loader); each trial
once.

The same file named twice (directly, through a folder or a JSON) is read once. Two different
files of the same trial (a recovered copy beside its original) are refused, naming both: which
of the two is the trial is the user's call, and counting both would weigh it twice.
"""

from __future__ import annotations

from pathlib import Path

from core.errors import InputFileError
from core.partial import PARTIAL_SUFFIX
from recorder.reader import episode_files
from study.analysis.result_loader import load_result_entries


def trial_files(inputs: list[str | Path]) -> list[Path]:
    """Every recording named, in order, each file once; ``.partial`` files only when named."""
    out: list[Path] = []
    seen: set[Path] = set()
    for raw in inputs:
        p = Path(raw)
        if p.suffix == ".json" and p.is_file():
            found = []
            for entry in load_result_entries([p]):
                for trial in entry.outcomes:
                    path = entry.trial_path(trial)
                    if path is None:
                        raise InputFileError(
                            p,
                            f"{entry.method}/{entry.task} seed {trial.seed}: no trial file listed",
                        )
                    if not path.exists():
                        raise InputFileError(path, f"no such trial recording (listed in {p})")
                    found.append(path)
        else:
            found = episode_files([p], include_partial=False)
        for path in found:
            key = path.resolve()
            if key not in seen:
                seen.add(key)
                out.append(path)
    return out


def refuse_incomplete(path: Path, has_outcome: bool) -> None:
    """A cut or still-``.partial`` recording has no outcome: its cause cannot be told."""
    if path.name.endswith(PARTIAL_SUFFIX) or not has_outcome:
        raise InputFileError(
            path,
            "an incomplete trial (no outcome recorded: interrupted or cut); not diagnosed. "
            "Rerun it (vtb eval --resume) or recover it (vtb recover)",
        )


def refuse_same_trial(trials: list[tuple[Path, str, str, int | None]]) -> None:
    """(path, source, task, seed) per file: two files of one trial are refused."""
    owner: dict[tuple[str, str, int], Path] = {}
    for path, source, task, seed in trials:
        if seed is None:
            continue
        first = owner.setdefault((source, task, seed), path)
        if first != path:
            raise InputFileError(
                path, f"the same trial ({source}, {task} seed {seed}) as {first}: give one of them"
            )
