"""scripts/trial_forces.py: contact figures read back from recorded episodes."""

import json
import re

import pytest

from .helpers import load_script


@pytest.fixture(scope="module")
def trial_forces():
    return load_script("trial_forces")


def test_figures_of_a_pressing_demo(trial_forces, recordings, capsys) -> None:
    assert trial_forces.main(["--demos", str(recordings)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3
    for line in lines:
        peak = float(re.search(r"peak +([\d.]+) N", line).group(1))
        miss = float(re.search(r"([\d.]+) cm off target", line).group(1))
        assert peak > 3.0 and miss < 2.0  # the operator presses on the pump head


def test_results_file_and_bad_input(trial_forces, recordings, tmp_path, capsys) -> None:
    demo = sorted(recordings.glob("*.mcap"))[0]
    entry = {"task": "pump_bottle", "method": "m", "outcomes": []}
    entry["outcomes"].append({"seed": 1, "strict": False, "loose": True, "file": str(demo)})
    good = tmp_path / "r.json"
    good.write_text(json.dumps([entry]))
    assert trial_forces.main([str(good)]) == 0
    assert "seed 1 loose" in capsys.readouterr().out
    assert trial_forces.main([str(tmp_path / "missing.json")]) == 2
    assert "missing.json" in capsys.readouterr().err
