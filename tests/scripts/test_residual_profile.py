"""scripts/residual_profile.py: the z component of residual targets, by contact torque."""

from dataset.backbones.hold import HoldBackbone
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig

from .helpers import load_script


def _script():
    return load_script("residual_profile")


def test_desired_targets_press_deeper_than_the_held_state(exported, tmp_path, capsys) -> None:
    res = tmp_path / "res"
    build_residuals(
        exported, HoldBackbone(), res, ResidualConfig(stride=2), progress=False, log=print
    )
    script = _script()
    dz, torque = script.z_residuals(res, every=1)
    assert len(dz) == len(torque) > 10
    # Holding the measured state while the operator presses: the desired pose is below it.
    assert dz.mean() < -0.005 and (torque > 0).all()
    capsys.readouterr()
    assert script.main([str(res), "--bins", "3"]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 4
    assert script.main([str(tmp_path / "nothing")]) == 2
    assert "nothing" in capsys.readouterr().err


def test_trials_against_a_recomputed_backbone(recordings, capsys) -> None:
    script = _script()
    paths = sorted(recordings.glob("*.mcap"))
    dz, torque = script.trial_residuals(paths, HoldBackbone(50))
    assert len(dz) == len(torque) > 10 and dz.mean() < -0.005  # the operator presses down
    args = ["--trials", *map(str, paths), "--backbone", "hold:50", "--edges", "0", "5", "100"]
    assert script.main(args) == 0
    assert len(capsys.readouterr().out.splitlines()) in (2, 3)
