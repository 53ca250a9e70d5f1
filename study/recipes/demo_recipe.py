"""A demonstration recipe run through the study's pipeline: N plain or disturbed demonstrations.

``vtb recipe --task T --demos N [--disturb SPEC] --out DIR`` records the recipe's demonstrations
once into a pool (``DIR/pool/<kind>/<task>/``, seeds 1000 on, as the study's demonstrations:
N = 25, 50, 100, 200 share their first episodes), links the first N into the recipe's own
study folder (``DIR/<recipe>/<task>/demos``) and runs the study there (export, backbone,
residuals, the methods' training, evaluation on the shared unseen seeds). Each method's entry,
with the recipe's name and its operator cost, goes to ``DIR/results/<task>/<recipe>_<method>.json``.
Every stage is skipped when its output is there, so an interrupted recipe resumes.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path

from core.errors import ConfigError, InputFileError
from core.run.atomic_file import write_json_atomic
from recorder.record import episode_id, episode_seed, record_many
from study.analysis.result_loader import BACKBONE_FIELDS
from study.methods.entry import BACKBONE_FOLDER
from study.recipes.cost import RecipeCost, recording_cost
from study.recipes.recipe import RESULTS, DemoRecipe
from study.study_config import StudyConfig
from study.training.backbones.registry import DEFAULT_POLICY
from teleop.config import TeleopConfig


def _link(source: Path, target: Path) -> None:
    """A hard link (same disk), else a copy: the recipe's folder stands without the pool."""
    if target.exists():
        return
    try:
        os.link(source, target)
    except OSError:
        shutil.copy2(source, target)


def demo_files(recipe: DemoRecipe, task: str, pool: Path) -> list[Path]:
    """The recipe's demonstrations in the pool, in seed order (recorded or not yet)."""
    return [
        pool / f"{episode_id(task, episode_seed(recipe.demo_seed, i))}.mcap"
        for i in range(recipe.demos)
    ]


def run_demo_recipe(
    recipe: DemoRecipe,
    task: str,
    out: Path,
    study: StudyConfig,
    *,
    log: Callable[[str], None] = print,
) -> list[Path]:
    """Run (or resume) one recipe on one task; returns the result files written."""
    from study.benchmark import run_study  # torch and lerobot load here, after the checks

    if study.tasks != (task,):
        raise ConfigError(f"a recipe runs one task at a time, got {', '.join(study.tasks)}")
    pool = out / "pool" / recipe.kind / task
    wanted = demo_files(recipe, task, pool)
    missing = sum(not p.exists() for p in wanted)
    if missing:
        log(f"[{recipe.name}] recording {missing} of {recipe.demos} demonstrations into {pool}")
        for partial in pool.glob("*.mcap.partial"):
            partial.unlink()  # an interrupted recording of ours: recorded again
        record_many(
            task,
            recipe.demos,
            pool,
            recipe.demo_seed,
            study.workers,
            TeleopConfig(),
            lambda s: log(
                f"[{recipe.name}] {s.path.name}: strict "
                f"{'yes' if s.result.success_strict else 'no'}, {s.result.duration:.1f} s"
            ),
            lambda dt: None,
            skip_finished=True,
            disturb=recipe.disturb,
        )
    if study.demo_seed != recipe.demo_seed:
        raise ConfigError(
            f"the study's demo seed {study.demo_seed} is not the recipe's {recipe.demo_seed}"
        )
    cell = out / cell_name(recipe, study.backbone_label)
    demos = cell / task / "demos"
    demos.mkdir(parents=True, exist_ok=True)
    for source in wanted:
        _link(source, demos / source.name)
    cost = recording_cost(wanted)
    run_study(cell, study, log=log)
    written = []
    for method in study.methods:
        source = cell / task / f"eval_{method}.json"
        if not source.exists():
            continue
        written.append(write_entry(source, out / RESULTS / task, recipe.name, cost, study))
    return written


def cell_name(recipe: DemoRecipe, label: str) -> str:
    """The recipe's study folder: its name, with the backbone's label
    (``StudyConfig.backbone_label``: the policy type, ``-init`` or ``-lora`` when fine-tuned
    from a pretrained checkpoint) unless it is ACT's from scratch."""
    return recipe.name if label == DEFAULT_POLICY else f"{recipe.name}-{label}"


def backbone_facts(backbone: Path) -> dict[str, float | None]:
    """The backbone's parameter count and training wall seconds from its checkpoint's summary
    (``BACKBONE_FIELDS``); None for what it does not record (a run trained before the count)."""
    from dataset.backbones.lerobot_policy import SUMMARY

    summary = backbone / SUMMARY
    try:
        data = json.loads(summary.read_text()) if summary.is_file() else {}
    except (OSError, ValueError) as exc:
        raise InputFileError(summary, f"unreadable ({exc})") from None
    if not isinstance(data, dict):
        raise InputFileError(summary, "not a backbone summary")
    return {k: data.get(k) for k in BACKBONE_FIELDS}


def write_entry(
    source: Path, folder: Path, recipe: str, cost: RecipeCost, study: StudyConfig | None = None
) -> Path:
    """The study's entry in ``source`` with its recipe, cost, backbone (policy type and, when
    fine-tuned, the pretrained checkpoint and whether through LoRA) and the backbone's size and
    training time (from ``backbone/`` beside ``source``), into ``folder`` (one file per recipe,
    backbone and method); trial files are stored relative to the new file's folder."""
    study = study or StudyConfig(tasks=("pump_bottle",))
    try:
        (entry,) = json.loads(source.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(source, f"not one evaluation entry ({exc})") from None
    folder.mkdir(parents=True, exist_ok=True)
    for outcome in entry.get("outcomes", []):
        trial = Path(outcome["file"])
        if not trial.is_absolute():
            trial = source.parent / trial
        outcome["file"] = os.path.relpath(trial, folder)
    entry["recipe"] = recipe
    entry["cost"] = cost.to_dict()
    entry["policy"] = study.policy
    if study.init is not None:
        entry["init"] = str(Path(study.init).resolve())
        entry["peft"] = study.peft
    entry["backbone"] = backbone_facts(source.parent / BACKBONE_FOLDER)
    label = study.backbone_label
    stem = recipe if label == DEFAULT_POLICY else f"{recipe}-{label}"
    target = folder / f"{stem}_{entry['method']}.json"
    write_json_atomic(target, [entry])
    return target
