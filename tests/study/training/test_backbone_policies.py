"""Every registered backbone policy trains on a tiny export and runs where ACT runs: as
``lerobot:PATH``, in the residual builder and in a closed-loop trial."""

import json
import shutil

import numpy as np
import pytest

from core.errors import ConfigError, InputFileError, UnknownNameError
from dataset.backbones.registry import make_backbone
from dataset.features import ENV_STATE, STATE
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig
from dataset.residuals.store import ResidualDataset
from recorder.reader import read_episode
from study.evaluation.evaluate import evaluate
from study.evaluation.settings import EvalSettings, MethodRun
from study.methods.names import MethodName
from study.training.backbone_train_config import BackboneTrainConfig
from study.training.backbones.registry import BACKBONE_POLICIES
from study.training.train_backbone import train_backbone
from tests.study.training.tiny_backbones import TINY, tiny_config


@pytest.fixture(scope="module", params=BACKBONE_POLICIES.names())
def trained(request, exported, tmp_path_factory):
    name = request.param
    out = tmp_path_factory.mktemp(name) / "ckpt"
    summary = train_backbone(
        exported, out, tiny_config(name), progress=False, log=lambda line: None
    )
    return name, out, summary


def _observation(keys) -> dict:
    rng = np.random.default_rng(0)
    obs = {"task": "press the pump head of the bottle all the way down"}
    for key in keys:
        shape = {STATE: (8,), ENV_STATE: (2,)}.get(key, (3, 48, 64))  # the fixture's cameras
        obs[key] = rng.random(shape)
    return obs


def test_the_registry_lists_every_policy_and_refuses_others() -> None:
    assert {"act", "diffusion", "smolvla"} <= set(BACKBONE_POLICIES.names())
    with pytest.raises(UnknownNameError, match="act.*diffusion.*smolvla"):
        BackboneTrainConfig(policy="pi0")


def test_a_policy_is_stored_and_read_back_as_its_type(trained) -> None:
    name, out, summary = trained
    assert summary["policy"] == name and summary["finished"]
    assert json.loads((out / "config.json").read_text())["type"] == name
    backbone = make_backbone(f"lerobot:{out}")
    assert backbone.horizon == 50 and set(summary["inputs"]) == backbone.input_keys
    obs = _observation(backbone.input_keys)
    first = backbone.predict_chunk(obs)
    assert first.shape == (50, 8) and np.isfinite(first).all()
    # One observation gives one chunk, whatever ran before (a sampler seeds its own noise).
    np.random.default_rng(0).random(3)
    np.testing.assert_array_equal(backbone.predict_chunk(obs), first)
    other = {**obs, STATE: obs[STATE] + 0.1}
    both = backbone.predict_chunks([obs, other])
    assert both.shape == (2, 50, 8)
    if name == "act":  # deterministic: a batch gives each observation's own chunk
        np.testing.assert_allclose(both[0], first, atol=1e-5)
        np.testing.assert_allclose(both[1], backbone.predict_chunk(other), atol=1e-5)
    for camera in (k for k in backbone.input_keys if k.startswith("observation.images.")):
        dark = backbone.predict_chunk({**obs, camera: np.zeros_like(obs[camera])})
        assert not np.allclose(dark, first)  # it looks at the camera


def test_a_policy_builds_residuals_and_runs_a_trial(trained, exported, tmp_path) -> None:
    name, out, _ = trained
    backbone = make_backbone(f"lerobot:{out}")
    res = tmp_path / "res"
    build_residuals(
        exported, backbone, res, ResidualConfig(stride=20), progress=False, log=lambda x: None
    )
    assert ResidualDataset(res).episodes[0].chunks.shape[1:] == (50, 8)
    result = evaluate(
        MethodRun(MethodName.BACKBONE, backbone),
        EvalSettings("pump_bottle", trials=1, seed=941, out=tmp_path / "trials", max_duration=0.5),
    )
    episode = read_episode(result.outcomes[0].file, images=False)
    assert episode.complete and np.isfinite(episode.q_des).all()


def test_a_checkpoint_of_one_type_is_refused_as_another(trained, exported, tmp_path) -> None:
    name, out, _ = trained
    other = next(n for n in BACKBONE_POLICIES.names() if n != name)
    with pytest.raises(ConfigError, match=f"policy.*{name}.*{other}"):
        train_backbone(
            exported,
            out,
            BackboneTrainConfig(**{**TINY, "steps": 4}, policy=other),
            resume=True,
            given={"policy"},
            progress=False,
            log=lambda line: None,
        )
    summary = json.loads((out / "vtb_backbone.json").read_text())
    copy = tmp_path / "relabelled"
    shutil.copytree(out, copy)
    (copy / "vtb_backbone.json").write_text(json.dumps({**summary, "policy": other}))
    with pytest.raises(InputFileError, match=f"{name} policy but.*says {other}"):
        make_backbone(f"lerobot:{copy}")
