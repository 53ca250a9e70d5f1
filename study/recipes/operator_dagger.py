"""DAgger with the scripted operator as the labeller (simulation only).

Round r rolls out the current policy (round r-1's backbone and adapter; round 0 is a
demonstration recipe's study folder) for N episodes with the operator labelling in shadow,
exports the demonstrations (those with strict success, as the study's export keeps) and every
round's labelled rollouts into one dataset, and retrains on it: the backbone, the adapter and
the refiner (``--retrain both``), or only one side, the other carried over from round r-1.
Each round then evaluates its methods on the shared unseen seeds. Every step is skipped when
its output is there, so an interrupted loop resumes; ``OUT/operator_dagger.json`` keeps the
settings (a rerun with others is refused, naming them) and each round's cost. With ``keep``
the loop is also kept small enough to commit and goes on from another machine
(``study.recipes.kept_rounds``).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path

from core.errors import ConfigError, InputFileError
from core.run.atomic_file import write_json_atomic
from dataset.backbones.registry import make_backbone
from dataset.export import export
from recorder.reader import episode_files, read_episode
from study.benchmark import (
    TaskStudy,
    build_the_residuals,
    evaluate_the_methods,
    train_the_backbone,
    train_the_methods,
)
from study.corrections.dagger import load_loop_state
from study.corrections.record_policy import PolicyRecording, record_policy
from study.methods.entry import BACKBONE_FOLDER
from study.methods.names import MethodName
from study.methods.registry import METHODS
from study.recipes.cost import recording_cost
from study.recipes.demo_recipe import write_entry
from study.recipes.kept_rounds import compare, keep_round, keep_state, kept_rollouts, restore
from study.recipes.label_gap import in_contact
from study.seeds import require_clear_of_evaluation
from study.study_config import StudyConfig

STATE_FILE = "operator_dagger.json"
DIFFER = "differ_from_kept"
"""In the state (round 0's demonstrations) and in a round's row (its rollouts): the recordings
made again from a kept loop whose content is not the kept one's."""
LABEL_GAP = "label_gap_in_contact"
"""In a round's row: the tool-point distance between its rollouts' labels and the policy's
command over their frames in contact (``study.recipes.label_gap``)."""
LOOP_FLAGS = {"start": "--from", "max_duration": "--limit"}
"""The flag of each stored setting not named ``--<setting>``."""
ROLLOUT_SEED = 50000
"""Round 1's first rollout; round r uses ROLLOUT_SEED + (r - 1) * episodes on: apart from the
demonstrations' (1000 on) and the evaluation's (100000 on) seeds."""


class Retrain(StrEnum):
    """What each round retrains on the aggregated data."""

    BACKBONE = "backbone"
    ADAPTER = "adapter"
    """The adapter and the refiner (the residual methods)."""
    BOTH = "both"


@dataclass(frozen=True)
class OperatorDagger:
    """One loop's settings; all but ``rounds`` must stay the same on resume."""

    task: str
    start: Path
    """Round 0: a study folder of the task (``demos/``, ``backbone/``, the methods' runs)."""
    rounds: int
    episodes: int = 20
    retrain: Retrain = Retrain.BOTH
    max_duration: float = 40.0
    """s per rollout."""

    def __post_init__(self) -> None:
        if self.rounds < 1 or self.episodes < 1:
            raise ConfigError(f"--rounds and --episodes must be at least 1, got {self.rounds}")
        require_clear_of_evaluation(
            f"--rounds {self.rounds} x --episodes {self.episodes}",
            ROLLOUT_SEED,
            self.rounds * self.episodes,
        )

    def identity(self) -> dict:
        return {
            "task": self.task,
            "start": str(self.start),
            "episodes": self.episodes,
            "retrain": self.retrain.value,
            "max_duration": self.max_duration,
        }


def _carry(source: Path, target: Path) -> None:
    """Use round r-1's run in round r (a symbolic link: nothing is trained again)."""
    if not target.exists():
        target.symlink_to(os.path.relpath(source, target.parent), target_is_directory=True)


def run_operator_dagger(
    cfg: OperatorDagger,
    out: Path,
    study: StudyConfig,
    *,
    keep: Path | None = None,
    log: Callable[[str], None] = print,
) -> list[Path]:
    """Run (or resume) the loop into ``out``, restored from and kept in ``keep`` when given;
    returns the result files written (every round's methods, recipe ``dagger-operator-rR``)."""
    identity = cfg.identity()
    flags = {k: LOOP_FLAGS.get(k, f"--{k}") for k in identity}
    differ = []
    if keep is not None:  # a kept loop of other settings is refused before anything is restored
        load_loop_state(keep, identity, flags, STATE_FILE)
        differ = restore(keep, cfg.task, cfg.start, out, STATE_FILE, log=log)
    demos = sorted(episode_files([cfg.start / "demos"], include_partial=False, require=True))
    vt_bridge = METHODS[MethodName.VT_BRIDGE].study_run
    assert vt_bridge is not None
    if not (cfg.start / BACKBONE_FOLDER).is_dir() or not (cfg.start / vt_bridge.folder).is_dir():
        raise InputFileError(cfg.start, "round 0 needs a trained backbone/ and adapter folder")
    out.mkdir(parents=True, exist_ok=True)
    state = load_loop_state(out, identity, flags, STATE_FILE)
    _note_differ(state, differ)
    kept = [p for p in demos if (o := read_episode(p, images=False).outcome) and o.success_strict]
    folders = {"backbone": BACKBONE_FOLDER, "adapter": vt_bridge.folder}
    if keep is not None:
        keep_round(keep, 0, cfg.start, demos, **folders)
    previous, rollouts, written = cfg.start, [], []
    for r in range(1, cfg.rounds + 1):
        base = out / f"round_{r}" / cfg.task
        base.mkdir(parents=True, exist_ok=True)
        folder = base / "rollouts"
        for stale in folder.glob("*.mcap.partial"):
            log(f"{stale}: an interrupted rollout, recorded again")
            stale.unlink()
        job = PolicyRecording(
            cfg.task,
            make_backbone(f"lerobot:{previous / BACKBONE_FOLDER}"),
            previous / vt_bridge.folder,
            correct=False,
            max_duration=cfg.max_duration,
            shadow=True,
        )
        log(f"[round {r}] {cfg.episodes} rollouts labelled by the operator in shadow")
        new = record_policy(
            job, cfg.episodes, ROLLOUT_SEED + (r - 1) * cfg.episodes, folder, skip_finished=True
        )
        recorded = sorted(episode_files([folder], include_partial=False))
        rollouts += recorded
        gap = in_contact(recorded, cfg.task)
        if gap is not None:  # labels that wind up run tens of centimetres from the robot
            log(
                f"[round {r}] labels in contact: {gap.median_mm:.1f} mm from the policy's "
                f"command (median; p90 {gap.p90_mm:.1f}, max {gap.max_mm:.1f}, "
                f"{gap.frames} frames)"
            )
        again = {s.path.name for s in new}
        kept_rows = [row for row in kept_rollouts(keep, r) or [] if row["file"] in again]
        differ = compare(folder, kept_rows, log)
        evaluations = [base / f"eval_{method}.json" for method in study.methods]
        if all(path.exists() for path in evaluations):
            log(f"[round {r}] evaluated already: its results are read back")
        else:
            _train_and_evaluate(cfg, base, study, previous, kept, rollouts, r, log)
        cost = recording_cost(demos) + recording_cost(rollouts)
        name = f"dagger-operator-r{r}"
        for source in evaluations:
            if source.exists():
                written.append(write_entry(source, out / "results" / cfg.task, name, cost))
        row = {"round": r, "rollouts": len(rollouts), "cost": cost.to_dict()}
        if gap is not None:
            row[LABEL_GAP] = gap.to_dict()
        old = next((x for x in state["rounds"] if x["round"] == r), {})
        _note_differ(row, [*old.get(DIFFER, []), *differ])
        state["rounds"] = [x for x in state["rounds"] if x["round"] != r] + [row]
        write_json_atomic(out / STATE_FILE, state)
        if keep is not None:
            keep_round(keep, r, base, recorded, evaluations=evaluations, **folders)
            keep_state(keep, state, STATE_FILE)
        previous = base
    return written


def _note_differ(record: dict, names: list[str]) -> None:
    """Recordings made again from a kept loop whose content is not the kept one's."""
    names = sorted({*record.get(DIFFER, []), *names})
    if names:
        record[DIFFER] = names


def _train_and_evaluate(
    cfg: OperatorDagger,
    base: Path,
    study: StudyConfig,
    previous: Path,
    kept: list[Path],
    rollouts: list[Path],
    r: int,
    log: Callable[[str], None],
) -> None:
    """Round ``r``'s export of ``kept`` demonstrations and every round's ``rollouts``, its
    retraining (what ``cfg.retrain`` says; the rest carried from ``previous``) and evaluation."""
    task_study = TaskStudy(cfg.task, base, study, log, None)
    if not task_study.lerobot.exists():
        log(f"[round {r}] exporting {len(kept)} demonstrations and {len(rollouts)} rollouts")
        export(
            [*kept, *rollouts],
            task_study.lerobot,
            include_incomplete=True,
            log=log,
            repo_id=f"local/{cfg.task}",
            progress=False,
            quiet=True,
        )
    if cfg.retrain is Retrain.ADAPTER:
        _carry(previous / BACKBONE_FOLDER, base / BACKBONE_FOLDER)
    backbone = train_the_backbone(task_study)
    if cfg.retrain is Retrain.BACKBONE:
        for method in task_study.chosen:
            if method.study_run is not None:
                _carry(previous / method.study_run.folder, base / method.study_run.folder)
    else:
        build_the_residuals(task_study, backbone)
    train_the_methods(task_study)
    evaluate_the_methods(task_study, backbone, [])
