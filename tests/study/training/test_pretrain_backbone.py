"""A generalist pretrained on two tasks' exports, fine-tuned on one through lerobot's PEFT path
(LoRA) or whole, read back as ``lerobot:PATH``; the refusals of both commands."""

import json
import shutil

import numpy as np
import pytest

from core.errors import ConfigError, InputFileError
from dataset.backbones.registry import make_backbone
from dataset.export import export
from dataset.features import CAMERAS, ENV_STATE, STATE, image_key
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualDataset
from study.methods.backbone import train_backbone_run
from study.methods.entry import TrainJob
from study.training.backbones.exports import open_exports, pooled_stats
from study.training.pretrain_backbone import pretrain_backbone
from study.training.train_backbone import train_backbone
from teleop.tasks.registry import TASKS
from tests.study.training.tiny_backbones import tiny_config


def _quiet(line: str) -> None:
    pass


@pytest.fixture(scope="module")
def generalist(exported, exported_plug, tmp_path_factory):
    out = tmp_path_factory.mktemp("pretrain") / "generalist"
    cfg = tiny_config("smolvla", steps=2)
    summary = pretrain_backbone([exported, exported_plug], out, cfg, progress=False, log=_quiet)
    return out, summary


@pytest.fixture(scope="module")
def lora(generalist, exported_plug, tmp_path_factory):
    base, _ = generalist
    out = tmp_path_factory.mktemp("lora") / "plug_lora"
    cfg = tiny_config("smolvla", steps=2, init=str(base), peft=True, lora_rank=4, lr=1e-2)
    summary = train_backbone(exported_plug, out, cfg, progress=False, log=_quiet)
    return out, summary


def _observation(task: str) -> dict:
    rng = np.random.default_rng(0)
    obs = {"task": TASKS.create(task).instruction, STATE: rng.random(8)}
    for camera in CAMERAS:
        obs[image_key(camera)] = rng.random((3, 48, 64))  # the fixtures' cameras
    return obs


def test_the_generalist_reads_what_both_tasks_share(generalist, exported, exported_plug):
    out, summary = generalist
    assert summary["finished"] and summary["policy"] == "smolvla"
    assert summary["dataset"] == [str(exported.resolve()), str(exported_plug.resolve())]
    assert STATE in summary["inputs"] and ENV_STATE not in summary["inputs"]
    backbone = make_backbone(f"lerobot:{out}")
    pump = backbone.predict_chunk(_observation("pump_bottle"))
    plug = backbone.predict_chunk(_observation("insert_plug"))
    assert pump.shape == (50, 8) and np.isfinite(pump).all()
    assert not np.allclose(pump, plug)  # the instruction tells the tasks apart


def test_the_statistics_are_pooled_over_both_exports(exported, exported_plug):
    pump, plug = open_exports([exported, exported_plug], "local/vtb")
    pooled = pooled_stats([pump, plug])
    n = [int(np.asarray(ds.meta.stats[STATE]["count"]).ravel()[0]) for ds in (pump, plug)]
    for key in (STATE, ENV_STATE, "action"):
        means = [np.asarray(ds.meta.stats[key]["mean"]) for ds in (pump, plug)]
        expected = (n[0] * means[0] + n[1] * means[1]) / sum(n)
        np.testing.assert_allclose(pooled[key]["mean"], expected, rtol=1e-6)


def test_lora_trains_far_fewer_weights_and_loads_back(lora, generalist, tmp_path):
    out, summary = lora
    base, pretrained = generalist
    assert summary["peft"] and summary["init"] == str(base.resolve())
    lora_only = summary["parameters"] - pretrained["parameters"]
    assert summary["trainable_parameters"] == lora_only  # every pretrained weight frozen
    assert 0 < lora_only < summary["parameters"] / 10
    assert json.loads((out / "config.json").read_text())["use_peft"] is True
    assert (out / "adapter_model.safetensors").is_file()
    # The pretrained weights stay as they were, and travel with the fine-tune.
    assert (out / "base/model.safetensors").read_bytes() == (
        base / "model.safetensors"
    ).read_bytes()
    moved = tmp_path / "moved"
    shutil.copytree(out, moved)
    obs = _observation("insert_plug")
    chunk = make_backbone(f"lerobot:{moved}").predict_chunk(obs)
    assert chunk.shape == (50, 8) and np.isfinite(chunk).all()
    before = make_backbone(f"lerobot:{base}").predict_chunk(obs)
    assert not np.allclose(chunk, before)  # the adapters changed it


def test_a_lora_fine_tune_builds_residuals(lora, exported_plug, tmp_path):
    out, _ = lora
    res = tmp_path / "res"
    backbone = make_backbone(f"lerobot:{out}")
    build_residuals(
        exported_plug, backbone, res, ResidualConfig(stride=20), progress=False, log=_quiet
    )
    chunks = ResidualDataset(res).episodes[0].chunks
    assert chunks.shape[1:] == (50, 8) and np.isfinite(chunks).all()


def test_a_lora_fine_tune_resumes(lora, exported_plug, tmp_path):
    out, _ = lora
    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    summary = train_backbone(
        exported_plug,
        copy,
        tiny_config("smolvla", steps=3),
        resume=True,
        given=set(),
        progress=False,
        log=_quiet,
    )
    assert summary["steps"] == 3 and summary["peft"]
    assert summary["trainable_parameters"] == lora[1]["trainable_parameters"]


def test_a_full_fine_tune_trains_every_weight(generalist, exported, tmp_path):
    base, pretrained = generalist
    cfg = tiny_config("smolvla", steps=1, init=str(base))
    summary = train_backbone(exported, tmp_path / "ft", cfg, progress=False, log=_quiet)
    assert not summary["peft"]
    assert summary["parameters"] == pretrained["parameters"]
    # as many as the pretraining trained (SmolVLA itself freezes the VLM's unused head)
    assert summary["trainable_parameters"] == pretrained["trainable_parameters"]
    chunk = make_backbone(f"lerobot:{tmp_path / 'ft'}").predict_chunk(_observation("pump_bottle"))
    assert np.isfinite(chunk).all()


def test_another_policy_type_is_refused_naming_both(generalist, exported, tmp_path):
    base, _ = generalist
    with pytest.raises(ConfigError, match=f"--init {base} is a smolvla policy, not --policy act"):
        train_backbone(exported, tmp_path / "x", tiny_config("act", init=str(base)), log=_quiet)
    assert not (tmp_path / "x").exists()


def test_features_that_do_not_fit_are_refused_naming_both(generalist, exported, tmp_path):
    base, _ = generalist
    cfg = tiny_config("smolvla", init=str(base), with_force=True)  # 21 state values, not 8
    with pytest.raises(ConfigError, match=f"--init {base} has observation.state.*{exported}"):
        train_backbone(exported, tmp_path / "x", cfg, log=_quiet)
    assert not (tmp_path / "x").exists()


def test_peft_needs_a_pretrained_checkpoint_and_not_a_lora_one(lora, exported, tmp_path):
    with pytest.raises(ConfigError, match="--peft.*--init"):
        tiny_config("smolvla", peft=True)
    out, _ = lora
    with pytest.raises(ConfigError, match="LoRA fine-tune"):
        train_backbone(exported, tmp_path / "x", tiny_config("smolvla", init=str(out)))


def test_pretraining_takes_a_policy_that_reads_the_instruction(exported, exported_plug, tmp_path):
    with pytest.raises(ConfigError, match="--policy act.*smolvla"):
        pretrain_backbone([exported, exported_plug], tmp_path / "x", tiny_config("act"))
    with pytest.raises(ConfigError, match="given twice"):
        pretrain_backbone([exported, exported], tmp_path / "x", tiny_config("smolvla"))
    with pytest.raises(InputFileError, match="no such folder"):
        pretrain_backbone([exported, tmp_path / "none"], tmp_path / "x", tiny_config("smolvla"))
    assert not (tmp_path / "x").exists()


def test_an_export_whose_shared_features_differ_is_refused(exported, recordings, tmp_path):
    force = tmp_path / "force"  # observation.state with the wrench and torques: 21 values
    export(
        [recordings / "pump_bottle_000003.mcap"],
        force,
        include_incomplete=True,
        state_with_force=True,
        log=_quiet,
        progress=False,
    )
    with pytest.raises(
        InputFileError, match=f"{force}: observation.state is shape \\(21,\\).*{exported}"
    ):
        pretrain_backbone([exported, force], tmp_path / "x", tiny_config("smolvla"), log=_quiet)
    assert not (tmp_path / "x").exists()


def test_an_unfinished_checkpoint_is_refused_as_init(generalist, exported, tmp_path):
    base, summary = generalist
    copy = tmp_path / "unfinished"
    shutil.copytree(base, copy)
    (copy / "vtb_backbone.json").write_text(json.dumps({**summary, "finished": False}))
    with pytest.raises(ConfigError, match=f"--init {copy}: unfinished"):
        train_backbone(exported, tmp_path / "x", tiny_config("smolvla", init=str(copy)))


def test_a_cell_backbone_started_elsewhere_is_refused(generalist, exported, tmp_path):
    base, _ = generalist
    run = tmp_path / "backbone"
    run.mkdir()
    trained = {"policy": "smolvla", "init": None, "steps": 2, "finished": True}
    (run / "vtb_backbone.json").write_text(json.dumps(trained))
    job = TrainJob(
        "pump_bottle", exported, run, None, None, 2, 2, 2, None, _quiet, "smolvla", str(base)
    )
    with pytest.raises(ConfigError, match=f"started from scratch, not {base.resolve()}"):
        train_backbone_run(job)
