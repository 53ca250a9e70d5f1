"""A backbone trained on CPU: lerobot's policy of the registered type
(``study.training.backbones``; the default, a small ACT, is the embedded backbone), from
scratch, or from a pretrained checkpoint (``study.training.backbone_init``: all of it, or
LoRA adapters alone), on one export or on several tasks' at once (``vtb pretrain-backbone``,
``study.training.backbones.exports``).

Its inputs are the joint state and the visible scene state only (no images, forces, torques
or hidden parameters) unless the policy type needs more; chunk size 50. With ``with_force``
(the force-backbone baseline) its ``observation.state`` also carries the estimated wrench
and external joint torques (``dataset.force_state``), since lerobot reads proprioception
from that key only. The checkpoint is a plain lerobot policy folder (policy, pre- and
post-processors, and ``vtb_backbone.json`` with the policy type, the state's names and the
training's progress), used as ``lerobot:CKPT`` everywhere else. SIGINT or SIGTERM writes
the checkpoint of the steps done, marked ``"finished": false``, as is the checkpoint kept
every ``checkpoint_every`` steps (a run killed outright loses no more than those);
``training_state/`` (the optimiser, the step and the random streams,
``core.run.random_state``) lets ``--resume`` continue it bitwise as if it had never
stopped, and evaluation refuses an unfinished backbone unless told otherwise.
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Callable, Collection, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import torch

from adapter.checkpoint import load_optimizer
from core.errors import ConfigError, InputFileError, OutputExistsError
from core.run.data_parallel import Objective
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import stored_training
from core.run.random_state import RandomState
from core.run.settings_check import check_resumed_training
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer
from dataset.backbones.lerobot_policy import SUMMARY
from dataset.features import ACTION, STATE
from dataset.force_state import (
    FORCE_STATE_NAMES,
    PLAIN_STATE_NAMES,
    state_layout,
    stats_with_force,
)
from dataset.torch_threads import use_training_threads
from study.training.backbone_checkpoint import TRAIN_STATE, load_trained, save_checkpoint
from study.training.backbone_init import init_config, load_init, require_fit, require_init
from study.training.backbone_train_config import BackboneTrainConfig, config_from_stored
from study.training.backbones.exports import open_exports, pooled_stats, require_shared
from study.training.backbones.registry import BACKBONE_POLICIES
from study.training.epoch_batches import EpochBatches


def read_summary(path: Path) -> dict | None:
    """The checkpoint's ``vtb_backbone.json`` (None for a lerobot checkpoint without it)."""
    summary = Path(path) / SUMMARY
    if not summary.is_file():
        return None
    try:
        data = json.loads(summary.read_text())
    except (OSError, ValueError) as exc:
        raise InputFileError(summary, f"unreadable ({exc})") from None
    if not isinstance(data, dict):
        raise InputFileError(summary, "not a backbone summary")
    return data


def trained_steps(folder: Path) -> float:
    """Steps a backbone checkpoint was trained (0 when missing; inf when it keeps no count, as
    a checkpoint trained before the count existed, taken as finished)."""
    if not folder.exists():
        return 0
    summary = read_summary(folder)
    if summary is None or "finished" not in summary:
        return float("inf")
    return int(summary["steps"])


def refuse_unfinished_backbone(spec: str, allow: bool = False) -> None:
    """A ConfigError for ``lerobot:PATH`` trained fewer steps than asked, unless ``allow``."""
    kind, _, arg = spec.partition(":")
    if kind != "lerobot" or allow:
        return
    summary = read_summary(Path(arg))
    if summary is not None and summary.get("finished") is False:
        raise ConfigError(
            f"--backbone {arg}: unfinished ({summary.get('steps')} of "
            f"{summary.get('steps_planned')} steps); continue it with vtb train-backbone "
            "--resume, or pass --allow-unfinished"
        )


def train_backbone(
    root: str | Path,
    out: str | Path,
    cfg: BackboneTrainConfig,
    *,
    repo_id: str = "local/vtb",
    progress: bool = True,
    resume: bool = False,
    log: Callable[[str], None] = print,
    given: Collection[str] | None = None,
) -> dict:
    """Train into ``out`` (new, or continued with ``resume``; settings of ``cfg`` other than
    the run's, those in ``given`` or all, are refused); returns the summary."""
    return train_on_exports(
        [root], out, cfg, repo_id=repo_id, progress=progress, resume=resume, log=log, given=given
    )


def train_on_exports(
    roots: Sequence[str | Path],
    out: str | Path,
    cfg: BackboneTrainConfig,
    *,
    repo_id: str = "local/vtb",
    progress: bool = True,
    resume: bool = False,
    log: Callable[[str], None] = print,
    given: Collection[str] | None = None,
) -> dict:
    """``train_backbone`` on one export or several at once (``study.training.backbones.
    exports``: the features every export shares, their pooled statistics)."""
    roots, out = [Path(r) for r in roots], Path(out)
    if out.exists() and not resume:
        raise OutputExistsError(out)
    if resume:
        cfg = _resumed_config(out, roots, cfg, given)
    init = None if cfg.init is None else require_init(cfg.init, cfg.policy)
    datasets = open_exports(roots, repo_id)  # checked before lerobot's policies load (seconds)
    ds = datasets[0]
    kind = BACKBONE_POLICIES.create(cfg.policy)
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.utils.feature_utils import dataset_to_policy_features

    use_training_threads()
    torch.manual_seed(cfg.seed)
    feats = dataset_to_policy_features(ds.meta.features)
    stored = ds.meta.features[STATE]
    layout = state_layout(stored.get("names"), int(stored["shape"][0]))
    if layout != PLAIN_STATE_NAMES and not cfg.with_force:
        raise ConfigError(f"{roots[0]}: its observation.state carries force; use --with-force")
    names, stats = PLAIN_STATE_NAMES, pooled_stats(datasets)
    if cfg.with_force:
        names = FORCE_STATE_NAMES
        if layout == PLAIN_STATE_NAMES:  # build the state with force from the three features
            stats = {**stats, STATE: stats_with_force(stats)}
            feats[STATE] = replace(feats[STATE], shape=(len(FORCE_STATE_NAMES),))
    with tempfile.TemporaryDirectory(prefix="vtb-backbone-") as support:
        if init is None:
            missing = [k for k in kind.inputs(feats) if k not in feats]
            if missing:
                raise InputFileError(
                    roots[0], f"no {', '.join(missing)}: --policy {cfg.policy} reads it"
                )
            config = kind.config(cfg, feats, Path(support))
        else:
            config = init_config(init, Path(support))
            require_fit(init, config, feats, names, roots[0])
        require_shared(roots, datasets, [*config.input_features, ACTION])
        if init is None:
            policy = make_policy(config, ds_meta=ds.meta)
            pre, post = make_pre_post_processors(config, dataset_stats=stats)
        else:
            policy, pre, post = load_init(init, cfg, config, stats, Path(support), ds.meta)
        model = _Model(policy, pre, post, Path(support), list(config.input_features), names)
        parts = [kind.samples(d, config, cfg.with_force, log) for d in datasets]
        data = parts[0] if len(parts) == 1 else torch.utils.data.ConcatDataset(parts)
        return _train(roots, out, cfg, model, data, resume=resume, progress=progress, log=log)


@dataclass(frozen=True)
class _Model:
    """What a training trains and saves: lerobot's policy and processors, and the files the
    checkpoint keeps beside them (``support``)."""

    policy: torch.nn.Module
    pre: object
    post: object
    support: Path
    inputs: list[str]
    state_names: tuple[str, ...]


def _policy_loss(policy: torch.nn.Module, batch: dict) -> torch.Tensor:
    """lerobot's training loss of a pre-processed batch."""
    return policy.forward(batch)[0]


POLICY_OBJECTIVE = Objective(_policy_loss)


def _train(
    roots: list[Path],
    out: Path,
    cfg: BackboneTrainConfig,
    model: _Model,
    data: torch.utils.data.Dataset,
    *,
    resume: bool,
    progress: bool,
    log: Callable[[str], None],
) -> dict:
    policy, pre = model.policy, model.pre
    trainable = [p for p in policy.parameters() if p.requires_grad]  # LoRA: the adapters
    optimizer = make_optimizer(trainable, cfg.lr, 1e-4)
    datasets = [str(r.resolve()) for r in roots]
    started = time.perf_counter()
    # Wall seconds over every session of the run; unknown (None) for good once a session
    # ran before the count existed.
    before = (read_summary(out) or {}).get("train_seconds") if resume else 0.0

    def summarize(step: int, loss_value: float) -> dict:
        spent = None if before is None else before + time.perf_counter() - started
        return {
            "steps": step,
            "steps_planned": cfg.steps,
            "finished": step >= cfg.steps,
            "final_loss": loss_value,
            "dataset": datasets[0] if len(datasets) == 1 else datasets,
            "policy": cfg.policy,
            "inputs": model.inputs,
            "state_names": list(model.state_names),
            "with_force": cfg.with_force,
            "chunk_size": cfg.chunk_size,
            "parameters": sum(p.numel() for p in policy.parameters()),
            "trainable_parameters": sum(p.numel() for p in trainable),
            "init": None if cfg.init is None else str(Path(cfg.init).resolve()),
            "peft": cfg.peft,
            "train_seconds": spent,
            "train": asdict(cfg),
        }

    with InterruptGuard() as guard:
        step, loss_value, random = 0, float("nan"), None
        if resume:
            load_trained(policy, out, cfg.peft)
            state = load_optimizer(out / TRAIN_STATE, optimizer)
            step, loss_value = int(state["step"]), float(state.get("final_loss", "nan"))
            random = RandomState.load(out / TRAIN_STATE)
            log(f"{out}: resuming from step {step} of {cfg.steps}")
        gen = torch.Generator().manual_seed(cfg.seed + step)
        if random is not None:
            random.restore(generator=gen)  # the epoch in progress, reshuffled as it was
        loader = torch.utils.data.DataLoader(
            data,
            batch_size=cfg.batch_size,
            shuffle=True,
            generator=gen,
            drop_last=len(data) > cfg.batch_size,
        )
        batches = EpochBatches(loader, gen, random)
        settings = LoopSettings(
            cfg.steps, 10.0, cfg.precision, desc="train-backbone", progress=progress,
            processes=cfg.processes, seed=cfg.seed,
        )  # fmt: skip

        def draw() -> dict:
            return pre(batches.next())

        def after(done: int, loss: float) -> None:
            if done < cfg.steps and done % cfg.checkpoint_every == 0:
                save_checkpoint(out, model, optimizer, summarize(done, loss), batches.state())
                if not progress:
                    log(f"{out}: step {done} of {cfg.steps}, loss {loss:.4f}")

        start = step
        loop = TrainLoop(settings, policy, optimizer, guard)
        step, last = loop.run(start, draw, POLICY_OBJECTIVE, after)
        loss_value = last if step > start else loss_value
        summary = summarize(step, loss_value)
        save_checkpoint(out, model, optimizer, summary, batches.state())
        if not summary["finished"]:
            guard.raise_if_interrupted(
                f"{out}: checkpoint of step {step} of {cfg.steps} kept, marked unfinished; "
                "continue with --resume"
            )
    return summary


def _resumed_config(
    out: Path, roots: list[Path], cfg: BackboneTrainConfig, given: Collection[str] | None
) -> BackboneTrainConfig:
    """The run's own configuration with the new step count; it must be this dataset's, and
    the settings in ``given`` (None: all) the run's."""
    summary = read_summary(out)
    if summary is None or not (out / TRAIN_STATE).is_dir():
        raise InputFileError(out, "nothing to resume (no vtb_backbone.json and training_state)")
    check_resumed_training(out / SUMMARY, summary.get("train"), asdict(cfg), given)
    trained = summary.get("dataset")
    asked = [str(r.resolve()) for r in roots]
    if (trained if isinstance(trained, list) else [trained]) != asked:
        shown = ", ".join(str(r) for r in roots)
        raise ConfigError(f"--resume: {out} was trained on {trained}, not {shown}")
    if cfg.steps < int(summary["steps"]):
        raise ConfigError(f"--steps {cfg.steps}: {out} already has {summary['steps']} steps")
    try:
        stored = config_from_stored(stored_training(summary["train"]))
        return replace(stored, steps=cfg.steps)
    except (KeyError, TypeError, ConfigError) as exc:
        raise InputFileError(out / SUMMARY, f"no training configuration ({exc})") from None
