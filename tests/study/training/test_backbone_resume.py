"""The embedded backbone: a run interrupted by SIGTERM is kept, marked unfinished, refused by
``vtb eval`` unless allowed, and ``--resume`` continues it from its step; one killed outright
resumes from its last kept checkpoint; either way it ends bitwise as a run never stopped."""

import json
import os
import signal

import pytest
import torch
from safetensors.torch import load_file

from core.errors import Interrupted
from study.training.train_backbone import BackboneTrainConfig, read_summary, train_backbone
from vtb.cli import main

TINY = dict(dim_model=32, heads=2, feedforward=64)


def test_interrupted_backbone_is_kept_refused_and_resumed(exported, tmp_path, capsys) -> None:
    out = tmp_path / "backbone"
    first = train_backbone(exported, out, BackboneTrainConfig(steps=2, **TINY), progress=False)
    assert first["finished"] and first["steps"] == 2

    def terminate(line: str) -> None:  # the resume announces its step, then a SIGTERM comes
        assert "resuming from step 2 of 500" in line
        os.kill(os.getpid(), signal.SIGTERM)

    with pytest.raises(Interrupted) as stop:
        train_backbone(
            exported,
            out,
            BackboneTrainConfig(steps=500, **TINY),
            progress=False,
            resume=True,
            log=terminate,
        )
    assert stop.value.exit_code == 143 and "--resume" in str(stop.value)
    summary = read_summary(out)
    assert summary["finished"] is False and summary["steps"] == 2
    assert summary["steps_planned"] == 500 and summary["train_seconds"] > 0
    assert not (tmp_path / "backbone.partial").exists()
    args = ["eval", "--task", "pump_bottle", "--backbone", f"lerobot:{out}", "--trials", "1"]
    args += ["--limit", "0.2", "--out", str(tmp_path / "t"), "--json", str(tmp_path / "e.json")]
    capsys.readouterr()
    assert main(args) == 2
    assert "--allow-unfinished" in capsys.readouterr().err
    assert not (tmp_path / "t").exists()
    argv = ["train-backbone", str(exported), "--out", str(out), "--resume", "--steps", "4"]
    assert main([*argv, "--quiet"]) == 0
    assert "resuming from step 2 of 4" in capsys.readouterr().out
    assert (
        read_summary(out)["finished"]
        and json.loads((out / "vtb_backbone.json").read_text())["steps"] == 4
    )
    # The training's wall time is summed over its sessions.
    assert read_summary(out)["train_seconds"] > summary["train_seconds"]


class _Killed(BaseException):
    """The process gone without a signal handler running (SIGKILL, a power cut)."""


def test_a_run_killed_outright_resumes_from_its_last_kept_checkpoint(exported, tmp_path) -> None:
    out, cfg = tmp_path / "backbone", BackboneTrainConfig(steps=5, checkpoint_every=2, **TINY)

    def die(line: str) -> None:  # right after the checkpoint of step 4 is in place
        if "step 4 of 5" in line:
            raise _Killed

    with pytest.raises(_Killed):
        train_backbone(exported, out, cfg, progress=False, log=die)
    kept = read_summary(out)
    assert kept["steps"] == 4 and kept["finished"] is False
    # A run from before the training time was recorded: its total stays unknown on resume.
    del kept["train_seconds"]
    (out / "vtb_backbone.json").write_text(json.dumps(kept))
    assert not (tmp_path / "backbone.partial").exists()
    lines: list[str] = []
    done = train_backbone(exported, out, cfg, progress=False, resume=True, log=lines.append)
    assert done["finished"] and done["steps"] == 5 and done["train_seconds"] is None
    assert lines == [f"{out}: resuming from step 4 of 5"], "no checkpoint logged after the last"


@pytest.mark.parametrize("stop", ["killed after a checkpoint", "finished early, then extended"])
def test_a_resumed_run_ends_bitwise_as_one_never_stopped(exported, tmp_path, stop) -> None:
    """Stopped in the middle of an epoch (about 6 batches of 64 an epoch here) and resumed past
    the epoch's end: the same shuffles and the same dropout as the run never stopped."""
    cfg = BackboneTrainConfig(steps=9, checkpoint_every=4, **TINY)
    straight = tmp_path / "straight"
    train_backbone(exported, straight, cfg, progress=False, log=lambda line: None)
    out = tmp_path / "resumed"
    if stop == "killed after a checkpoint":

        def die(line: str) -> None:
            if "step 4 of 9" in line:
                raise _Killed

        with pytest.raises(_Killed):
            train_backbone(exported, out, cfg, progress=False, log=die)
    else:
        train_backbone(
            exported, out, BackboneTrainConfig(steps=4, checkpoint_every=4, **TINY), progress=False
        )
    assert read_summary(out)["steps"] == 4
    train_backbone(exported, out, cfg, progress=False, resume=True, log=lambda line: None)
    a, b = load_file(straight / "model.safetensors"), load_file(out / "model.safetensors")
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    assert read_summary(out)["final_loss"] == read_summary(straight)["final_loss"]
