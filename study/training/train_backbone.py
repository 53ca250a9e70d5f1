"""A backbone trained from scratch on CPU: lerobot's policy of the registered type
(``study.training.backbones``; the default, a small ACT, is the embedded backbone).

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
import shutil
import tempfile
import time
from collections.abc import Callable, Collection
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import torch

from adapter.checkpoint import load_optimizer, load_weights, save_optimizer
from core.errors import ConfigError, InputFileError, OutputExistsError
from core.partial import partial_path
from core.run.atomic_file import write_failure
from core.run.interrupt_guard import InterruptGuard
from core.run.precision import stored_training
from core.run.random_state import RandomState
from core.run.settings_check import check_resumed_training
from core.run.train_loop import LoopSettings, TrainLoop, make_optimizer
from dataset.backbones.lerobot_policy import SUMMARY
from dataset.features import STATE
from dataset.force_state import (
    FORCE_STATE_NAMES,
    PLAIN_STATE_NAMES,
    state_layout,
    stats_with_force,
)
from dataset.lerobot_root import open_dataset
from dataset.torch_threads import use_training_threads
from study.training.backbone_train_config import BackboneTrainConfig, config_from_stored
from study.training.backbones.registry import BACKBONE_POLICIES

TRAIN_STATE = "training_state"
"""Folder in the checkpoint: optimiser state and step, for ``--resume``."""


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


class _EpochBatches:
    """The loader's batches, epoch after epoch, with where the loop is in its epoch: a
    resumed loop reshuffles the epoch it was in as it was and skips the batches it had drawn,
    then restores torch's global stream (dropout) as it was at the checkpoint."""

    def __init__(self, loader, gen: torch.Generator, random: RandomState | None) -> None:
        self.loader, self.gen, self.random = loader, gen, random
        self.skip = 0 if random is None else random.drawn
        self.epoch, self.drawn = gen.get_state(), self.skip
        self._batches = None

    def next(self) -> dict:
        while True:
            if self._batches is None:
                self.epoch, self.drawn = self.gen.get_state(), 0
                self._batches = iter(self.loader)
            batch = next(self._batches, None)
            if batch is None:
                self._batches = None
                continue
            self.drawn += 1
            if not self.skip:
                return batch
            self.skip -= 1
            if self.random is not None and not self.skip:
                self.random.restore()  # dropout's stream as at the checkpoint

    def state(self) -> RandomState:
        """Every stream now, with the epoch's start and the batches drawn since."""
        return RandomState.capture(self.epoch, drawn=self.drawn)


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
    root, out = Path(root), Path(out)
    if out.exists() and not resume:
        raise OutputExistsError(out)
    if resume:
        cfg = _resumed_config(out, root, cfg, given)
    ds = open_dataset(root, repo_id)  # checked before lerobot's policies load (seconds)
    kind = BACKBONE_POLICIES.create(cfg.policy)
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.utils.feature_utils import dataset_to_policy_features

    use_training_threads()
    torch.manual_seed(cfg.seed)
    feats = dataset_to_policy_features(ds.meta.features)
    stored = ds.meta.features[STATE]
    layout = state_layout(stored.get("names"), int(stored["shape"][0]))
    if layout != PLAIN_STATE_NAMES and not cfg.with_force:
        raise ConfigError(f"{root}: its observation.state carries force; use --with-force")
    names, stats = PLAIN_STATE_NAMES, ds.meta.stats
    if cfg.with_force:
        names = FORCE_STATE_NAMES
        if layout == PLAIN_STATE_NAMES:  # build the state with force from the three features
            stats = {**stats, STATE: stats_with_force(stats)}
            feats[STATE] = replace(feats[STATE], shape=(len(FORCE_STATE_NAMES),))
    missing = [k for k in kind.inputs(feats) if k not in feats]
    if missing:
        raise InputFileError(root, f"no {', '.join(missing)}: --policy {cfg.policy} reads it")
    with tempfile.TemporaryDirectory(prefix="vtb-backbone-") as support:
        config = kind.config(cfg, feats, Path(support))
        policy = make_policy(config, ds_meta=ds.meta)
        pre, post = make_pre_post_processors(config, dataset_stats=stats)
        model = _Model(policy, pre, post, Path(support), list(config.input_features), names)
        data = kind.samples(ds, config, cfg.with_force, log)
        return _train(root, out, cfg, model, data, resume=resume, progress=progress, log=log)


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


def _train(
    root: Path,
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
    optimizer = make_optimizer(policy.parameters(), cfg.lr, 1e-4)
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
            "dataset": str(root.resolve()),
            "policy": cfg.policy,
            "inputs": model.inputs,
            "state_names": list(model.state_names),
            "with_force": cfg.with_force,
            "chunk_size": cfg.chunk_size,
            "parameters": sum(p.numel() for p in policy.parameters()),
            "train_seconds": spent,
            "train": asdict(cfg),
        }

    with InterruptGuard() as guard:
        step, loss_value, random = 0, float("nan"), None
        if resume:
            load_weights(policy, out)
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
        batches = _EpochBatches(loader, gen, random)
        settings = LoopSettings(
            cfg.steps, 10.0, cfg.precision, desc="train-backbone", progress=progress
        )

        def loss_of() -> torch.Tensor:
            return policy.forward(pre(batches.next()))[0]

        def after(done: int, loss: float) -> None:
            if done < cfg.steps and done % cfg.checkpoint_every == 0:
                _save(out, model, optimizer, summarize(done, loss), batches.state())
                if not progress:
                    log(f"{out}: step {done} of {cfg.steps}, loss {loss:.4f}")

        start = step
        step, last = TrainLoop(settings, policy, optimizer, guard).run(start, loss_of, after)
        loss_value = last if step > start else loss_value
        summary = summarize(step, loss_value)
        _save(out, model, optimizer, summary, batches.state())
        if not summary["finished"]:
            guard.raise_if_interrupted(
                f"{out}: checkpoint of step {step} of {cfg.steps} kept, marked unfinished; "
                "continue with --resume"
            )
    return summary


def _resumed_config(
    out: Path, root: Path, cfg: BackboneTrainConfig, given: Collection[str] | None
) -> BackboneTrainConfig:
    """The run's own configuration with the new step count; it must be this dataset's, and
    the settings in ``given`` (None: all) the run's."""
    summary = read_summary(out)
    if summary is None or not (out / TRAIN_STATE).is_dir():
        raise InputFileError(out, "nothing to resume (no vtb_backbone.json and training_state)")
    check_resumed_training(out / SUMMARY, summary.get("train"), asdict(cfg), given)
    if summary.get("dataset") != str(root.resolve()):
        raise ConfigError(f"--resume: {out} was trained on {summary.get('dataset')}, not {root}")
    if cfg.steps < int(summary["steps"]):
        raise ConfigError(f"--steps {cfg.steps}: {out} already has {summary['steps']} steps")
    try:
        stored = config_from_stored(stored_training(summary["train"]))
        return replace(stored, steps=cfg.steps)
    except (KeyError, TypeError, ConfigError) as exc:
        raise InputFileError(out / SUMMARY, f"no training configuration ({exc})") from None


def _save(
    out: Path,
    model: _Model,
    optimizer: torch.optim.Optimizer,
    summary: dict,
    random: RandomState,
) -> None:
    """The lerobot checkpoint with its support files, the summary and the training state
    (with the loop's ``random`` streams), built beside ``out`` and moved into place whole
    (replacing an unfinished one)."""
    tmp = partial_path(out)
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        shutil.copytree(model.support, tmp)
        model.policy.save_pretrained(tmp)
        model.pre.save_pretrained(tmp)
        model.post.save_pretrained(tmp)
        (tmp / TRAIN_STATE).mkdir()
        save_optimizer(tmp / TRAIN_STATE, optimizer, {"step": summary["steps"], **summary}, random)
        (tmp / SUMMARY).write_text(json.dumps(summary, indent=1))
    except BaseException as exc:  # an interrupt or a full disk: nothing half-written stays
        shutil.rmtree(tmp, ignore_errors=True)
        failure = write_failure(out, exc)
        if failure is not None:
            raise failure from None
        raise
    old = out.with_name(out.name + ".old")
    if out.exists():
        shutil.rmtree(old, ignore_errors=True)
        out.rename(old)
    tmp.rename(out)
    shutil.rmtree(old, ignore_errors=True)
