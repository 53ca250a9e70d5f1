"""An operator-labelled DAgger loop kept small enough to commit, so that it goes on elsewhere.

A loop of three rounds outlasts a session, and the next session may start on a machine that
has only what was committed. Round r+1 needs only round r's policy (the backbone and the
VT-Bridge adapter, a few MB) and every recording so far, and a seed fixes a recording. So
``--keep DIR`` writes, as the loop starts and as each round ends:

DIR/operator_dagger.json        the loop's state (settings, every round's cost)
DIR/round_0/demos.json          each demonstration of round 0: file, seed, disturbance SPEC,
                                content digest (``recorder.content_digest``)
DIR/round_R/backbone/           round R's backbone, without its optimiser state
DIR/round_R/<adapter folder>/   round R's VT-Bridge run: config, latest.json, final weights
DIR/round_R/eval_<method>.json  round R's evaluation entries (R >= 1)
DIR/round_R/rollouts.json       round R's labelled rollouts: file and content digest (R >= 1)

On a machine without the loop's folders, ``restore`` puts each kept round back where the loop
keeps it (the same ``--from`` and ``--out`` paths) and records the demonstrations again; the
loop then records the missing rollouts of each evaluated round again with the kept policy,
skips that round's training and evaluation, and goes on from the first round not evaluated.
Every recording made again is compared with its kept digest; one that differs (another
processor's arithmetic can move a contact) is said and listed in the round's state, never
silently used.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path

from core.errors import InputFileError
from core.partial import partial_path
from core.run.atomic_file import write_json_atomic
from core.run.run_folder import CONFIG, LATEST, latest_checkpoint
from recorder.content_digest import content_digest
from recorder.metadata import EpisodeHeader
from recorder.reader import read_episode
from recorder.record import record_many
from teleop.config import TeleopConfig
from teleop.disturbance.spec import parse_disturb

DEMOS = "demos.json"
ROLLOUTS = "rollouts.json"
BACKBONE_FILES = ("training_state",)
"""What a kept backbone leaves out (the optimiser: a kept round is never trained again)."""


def round_folder(keep: Path, r: int) -> Path:
    return keep / f"round_{r}"


def _digests(files: Sequence[Path]) -> list[dict]:
    return [{"file": p.name, "digest": content_digest(p)} for p in files]


def _copy_policy(source: Path, target: Path, backbone: str, adapter: str) -> None:
    """The backbone folder and the adapter run's final checkpoint, weights and state only."""
    shutil.copytree(
        source / backbone, target / backbone, ignore=shutil.ignore_patterns(*BACKBONE_FILES)
    )
    run, kept = source / adapter, target / adapter
    last = latest_checkpoint(run)
    if last is None:
        raise InputFileError(run, "has no checkpoint to keep")
    (kept / "checkpoints" / last.name).mkdir(parents=True)
    for name in (CONFIG, LATEST):
        shutil.copy2(run / name, kept / name)
    for name in ("model.safetensors", "state.json"):
        shutil.copy2(last / name, kept / "checkpoints" / last.name / name)


def keep_round(
    keep: Path,
    r: int,
    base: Path,
    recordings: Sequence[Path],
    *,
    backbone: str,
    adapter: str,
    evaluations: Sequence[Path] = (),
) -> None:
    """Keep round ``r`` (its folder ``base``; ``recordings``: round 0's demonstrations or
    round r's rollouts), built beside its place and moved in whole; a kept round stays."""
    target = round_folder(keep, r)
    if target.exists():
        return
    tmp = partial_path(target)
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        tmp.mkdir(parents=True)
        _copy_policy(base, tmp, backbone, adapter)
        for path in evaluations:
            shutil.copy2(path, tmp / path.name)
        if r == 0:
            headers = [_header(p) for p in recordings]
            rows = [
                {**row, "seed": h.seed, "disturbance": h.disturbance}
                for row, h in zip(_digests(recordings), headers, strict=True)
            ]
            write_json_atomic(tmp / DEMOS, rows)
        else:
            write_json_atomic(tmp / ROLLOUTS, _digests(recordings))
        tmp.rename(target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _header(path: Path) -> EpisodeHeader:
    header = read_episode(path, images=False).header
    if header is None:
        raise InputFileError(path, "has no episode header: its seed cannot be kept")
    return header


def keep_state(keep: Path, state: dict, state_file: str) -> None:
    keep.mkdir(parents=True, exist_ok=True)
    write_json_atomic(keep / state_file, state)


def _read(path: Path, *keys: str) -> list[dict]:
    """The rows of a kept list, each with ``file``, ``digest`` and ``keys``."""
    need = {"file", "digest", *keys}
    try:
        rows = json.loads(path.read_text())
        if not isinstance(rows, list) or not all(
            isinstance(r, dict) and need <= r.keys() for r in rows
        ):
            raise ValueError(f"not a list of {{{', '.join(sorted(need))}}}")
    except (OSError, ValueError) as exc:
        raise InputFileError(path, f"unreadable kept recordings ({exc})") from None
    return rows


def _put_back(source: Path, target: Path) -> bool:
    if target.exists() or target.is_symlink() or not source.exists():
        return False
    target.parent.mkdir(parents=True, exist_ok=True)
    if source.is_dir():
        shutil.copytree(source, target)
    else:
        shutil.copy2(source, target)
    return True


def restore(
    keep: Path,
    task: str,
    start: Path,
    out: Path,
    state_file: str,
    *,
    log: Callable[[str], None] = print,
) -> list[str]:
    """Put the kept rounds back where they are missing and record round 0's missing
    demonstrations again; returns those of them that differ from their kept digest. A loop
    folder that has everything loses nothing."""
    if not keep.is_dir():
        return []
    if _put_back(keep / state_file, out / state_file):
        log(f"{out / state_file}: the loop's state, from {keep}")
    r = 0
    while (kept := round_folder(keep, r)).is_dir():
        base = start if r == 0 else out / f"round_{r}" / task
        for item in sorted(kept.iterdir()):
            if item.name not in (DEMOS, ROLLOUTS) and _put_back(item, base / item.name):
                log(f"{base / item.name}: round {r}'s, from {keep}")
        r += 1
    demos = round_folder(keep, 0) / DEMOS
    if not demos.is_file():
        return []
    folder, again = start / "demos", []
    for row in _read(demos, "seed", "disturbance"):
        path = folder / row["file"]
        if path.exists():
            continue
        log(f"{path}: recorded again (seed {row['seed']})")
        disturb = parse_disturb(row["disturbance"]) if row.get("disturbance") else ()
        record_many(
            task,
            1,
            folder,
            int(row["seed"]),
            1,
            TeleopConfig(),
            lambda summary: None,
            lambda dt: None,
            skip_finished=True,
            disturb=disturb,
        )
        again.append(row)
    return compare(folder, again, log)


def compare(folder: Path, rows: list[dict], log: Callable[[str], None] = print) -> list[str]:
    """The recordings of ``rows`` in ``folder`` whose content is not the kept digest's, each
    said."""
    differ = []
    for row in rows:
        path = folder / row["file"]
        if not path.exists():
            raise InputFileError(path, "kept, but neither here nor recorded again")
        if content_digest(path) != row["digest"]:
            log(f"{path}: recorded again, and not the same as the kept recording")
            differ.append(row["file"])
    return differ


def kept_rollouts(keep: Path | None, r: int) -> list[dict] | None:
    """Round ``r``'s kept rollout digests, None when it is not kept."""
    if keep is None or not (path := round_folder(keep, r) / ROLLOUTS).is_file():
        return None
    return _read(path)
