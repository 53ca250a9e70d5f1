"""scripts/residual_scale.py: residual targets' size, demonstrations against rollouts."""

import json

from dataset.backbones.hold import HoldBackbone
from dataset.residuals.build import build_residuals
from dataset.residuals.config import ResidualConfig

from .helpers import load_script


def test_demonstrations_and_rollouts_are_told_apart_by_seed(exported, tmp_path, capsys) -> None:
    res = tmp_path / "res"
    build_residuals(
        exported, HoldBackbone(), res, ResidualConfig(stride=2), progress=False, log=print
    )
    manifest = json.loads((res / "manifest.json").read_text())
    ids = manifest["source"]["episodes"]
    assert len(ids) >= 2
    ids[-1] = ids[-1].rsplit("_", 1)[0] + "_050003"  # as if a DAgger rollout
    (res / "manifest.json").write_text(json.dumps(manifest))
    script = load_script("residual_scale")
    groups = script._scale(res)
    assert len(groups["demonstrations"]) == len(ids) - 1 and len(groups["rollouts"]) == 1
    assert all(0.0 < rms <= largest for rms, largest in groups["demonstrations"])
    capsys.readouterr()
    assert script.main([str(res)]) == 0
    assert len(capsys.readouterr().out.splitlines()) == 4  # header, rule, two kinds
    assert script.main([str(res), str(tmp_path / "nothing")]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "nothing" in captured.err  # checked before printing
    ids[0] = "pump_bottle"  # an id without its seed
    (res / "manifest.json").write_text(json.dumps(manifest))
    assert script.main([str(res)]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and "manifest.json" in captured.err and "no seed" in captured.err
