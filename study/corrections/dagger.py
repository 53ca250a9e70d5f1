"""The correction loop (DAgger with a bilateral leader): record, export, residuals, retrain.

Round r (``OUT/round_R/``) records N corrected rollouts of the current policy (the backbone
with the adapter of round r-1, the given ``--adapter`` for round 1) into ``rollouts/``,
exports them (failed ones too: a correction is data whether or not it rescued the trial) to
``export/``, builds their residuals against the same backbone and with the same settings as
the demonstrations' set (``residuals/``), and trains ``adapter/`` from the previous adapter's
weights (``--init``) on the demonstrations' residuals plus every round's corrections so far.

Each step of a round is skipped when its output is there and finished, so an interrupted
loop resumes where it stopped: finished episodes are kept (an interrupted one is recorded
again), the export and residual steps are atomic, the training resumes from its checkpoint.
``OUT/dagger.json`` keeps the settings (a rerun with other settings is refused) and, per
round, the operator's effort: interventions and the fraction of time intervened.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from adapter.train import train_adapter
from core.errors import (
    ConfigError,
    EmptyInputError,
    InputFileError,
    require_positive,
    require_seed,
)
from core.run.atomic_file import write_json_atomic
from core.run.run_folder import load_run_config
from core.run.run_status import refuse_unfinished, run_status
from core.run.settings_check import refuse_changed
from dataset.backbone import Backbone
from dataset.export import export
from dataset.features import WRENCH_NAMES
from dataset.library_noise import library_noise
from dataset.residuals.build import build_residuals
from dataset.residuals.choices import Space, Target
from dataset.residuals.config import ResidualConfig
from recorder.reader import episode_files
from study.corrections.dagger_config import DaggerConfig
from study.corrections.record_policy import PolicyRecording, operator_effort, record_policy
from study.seeds import require_clear_of_evaluation
from study.training.train_backbone import refuse_unfinished_backbone
from teleop.robot.panda_model import ARM_JOINTS
from teleop.tasks.registry import TASKS

STATE_FILE = "dagger.json"
FLAGS = {
    "task": "--task",
    "backbone": "--backbone",
    "adapter": "--adapter",
    "episodes": "--episodes",
    "seed": "--seed",
    "max_duration": "--limit",
    "passive_weight": "--passive-weight",
    "steps": "--steps",
    "camera": "--camera-size",
}
"""The flag of each setting a rerun must share."""


def _demo_residuals(adapter: Path, backbone: Backbone) -> tuple[list[Path], ResidualConfig]:
    """The residual sets the initial adapter was trained on, and their settings."""
    config = load_run_config(adapter)
    try:
        given = config["residuals"]
        manifest = config["manifest"]
        c = manifest["config"]
        settings = (Target(manifest["target"]), Space(manifest["space"]), c["window"], c["horizon"])
        extra = (int(c.get("stride", 1)), int(c.get("latency", 0)))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputFileError(adapter / "config.json", f"no residual settings ({exc})") from None
    if manifest.get("backbone") != backbone.id:
        raise ConfigError(
            f"--adapter {adapter} was trained on residuals of {manifest.get('backbone')}, "
            f"not of --backbone {backbone.id}"
        )
    target, space, window, horizon = settings
    # The rollouts' residuals carry the export's force names; a mismatch would only surface
    # at the first training, after a round of rollouts.
    names = list(ARM_JOINTS) if space is Space.JOINT else WRENCH_NAMES
    if manifest.get("force_names") != names:
        raise ConfigError(
            f"--adapter {adapter} was trained on residuals whose force_names are "
            f"{manifest.get('force_names')}, not the exports' {names}: the rollouts' residuals "
            "could not be mixed with them"
        )
    roots = [Path(p) for p in ([given] if isinstance(given, str) else given)]
    residual = ResidualConfig(target, space, int(window), int(horizon), *extra)
    return roots, residual


def load_loop_state(
    out: Path, identity: dict, flags: dict[str, str], state_file: str = STATE_FILE
) -> dict:
    """A loop's state in ``out/state_file`` (a fresh one when there is none), refused when its
    stored settings differ from ``identity`` (``flags`` names each setting's flag)."""
    path = out / state_file
    if not path.exists():
        return {"settings": identity, "rounds": []}
    try:
        state = json.loads(path.read_text())
        saved = state["settings"]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise InputFileError(path, f"unreadable loop state ({exc})") from None
    if not isinstance(saved, dict):
        raise InputFileError(path, "unreadable loop state (settings is not an object)")
    refuse_changed(out, saved, identity, flags=flags)
    return state


def run_dagger(
    cfg: DaggerConfig,
    backbone: Backbone,
    out: Path,
    *,
    progress: bool = False,
    log: Callable[[str], None] = print,
) -> dict:
    """Run (or resume) the loop into ``out``; returns the state written to ``dagger.json``."""
    TASKS.create(cfg.task)
    require_positive("--rounds", cfg.rounds)
    require_positive("--episodes", cfg.episodes)
    require_positive("--limit", cfg.max_duration)
    require_seed("--seed", cfg.seed)
    require_clear_of_evaluation(
        f"--seed {cfg.seed} with --rounds {cfg.rounds} x --episodes {cfg.episodes}",
        cfg.seed,
        cfg.rounds * cfg.episodes,
    )
    ResidualConfig(passive_weight=cfg.passive_weight)  # checks the weight
    refuse_unfinished(cfg.adapter, "--adapter", allow_flag=False)
    refuse_unfinished_backbone(backbone.id, False)  # before round_1/ exists
    demos, residual = _demo_residuals(cfg.adapter, backbone)
    residual = replace(residual, passive_weight=cfg.passive_weight)
    state = load_loop_state(out, cfg.identity(backbone), FLAGS) if out.is_dir() else None
    out.mkdir(parents=True, exist_ok=True)
    if state is None or not (out / STATE_FILE).exists():
        # Stored before the first rollout: a rerun after an interruption in round 1 is
        # checked against them too, not only one after a finished round.
        state = {"settings": cfg.identity(backbone), "rounds": []}
        write_json_atomic(out / STATE_FILE, state)
    previous, corrections = cfg.adapter, []
    quiet = (lambda line: None) if not progress else log
    for r in range(1, cfg.rounds + 1):
        folder = out / f"round_{r}"
        folder.mkdir(exist_ok=True)
        rollouts, root = folder / "rollouts", folder / "export"
        res, run = folder / "residuals", folder / "adapter"
        for stale in rollouts.glob("*.mcap.partial"):
            log(f"{stale}: an interrupted rollout, recorded again")
            stale.unlink()
        job = PolicyRecording(
            cfg.task, backbone, previous, True, cfg.max_duration, camera=cfg.camera
        )
        record_policy(
            job,
            cfg.episodes,
            cfg.seed + (r - 1) * cfg.episodes,
            rollouts,
            skip_finished=True,
        )
        files = episode_files([rollouts], include_partial=False)
        export(
            files, root, include_incomplete=True, log=quiet, progress=progress, quiet=not progress
        )
        try:
            if not res.exists():
                with library_noise(not progress):
                    build_residuals(root, backbone, res, residual, progress=progress, log=quiet)
        except EmptyInputError as exc:
            # Nothing corrected to learn from: this round keeps the previous adapter, and a
            # rerun comes back here (no residual set or unfinished run left to block it).
            skipped = f"training skipped, the adapter stays {previous}: {exc}"
        else:
            skipped = ""
            corrections.append(res)
            _train_round(cfg, demos, corrections, previous, run, r, progress, log)
        interventions, fraction = operator_effort(files)
        row = {
            "round": r,
            "adapter": str(previous if skipped else run),
            "episodes": len(files),
            "interventions": interventions,
            "intervened_fraction": fraction,
            **({"skipped": skipped} if skipped else {}),
        }
        state["rounds"] = [x for x in state["rounds"] if x["round"] != r] + [row]
        write_json_atomic(out / STATE_FILE, state)
        log(
            f"round {r}: {len(files)} rollouts, {interventions} interventions, "
            f"{100 * fraction:.0f}% of the time intervened -> " + (skipped if skipped else str(run))
        )
        previous = previous if skipped else run
    return state


def _train_round(
    cfg: DaggerConfig,
    demos: list[Path],
    corrections: list[Path],
    previous: Path,
    run: Path,
    r: int,
    progress: bool,
    log: Callable[[str], None],
) -> None:
    """Train round ``r``'s adapter (or finish its interrupted training) on the demonstrations
    and every round's corrections so far, from the previous adapter's weights."""
    if run.exists() and run_status(run).finished:
        return
    resume = (run / "config.json").is_file()
    train_adapter(
        [*demos, *corrections],
        run,
        cfg.train,
        resume=resume,
        progress=progress,
        init=None if resume else previous,
        run_info={"dagger_round": r},
        log=log,
    )
