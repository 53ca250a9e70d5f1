"""A dataset's contents are not dropped or misstated: policy rollouts appended to a
demonstration export (whose columns would be dropped) and ``--passive-weight`` on a set with
no corrections (which would do nothing) are refused; the provenance listing stores its files
relative to the dataset root, so it is read the same from any folder."""

from __future__ import annotations

import json
import os
import shutil

import pytest

from dataset.sources import SOURCES_FILE, read_sources
from tests.bad_input.refusal import assert_refused, snapshot
from vtb.cli import main


@pytest.mark.parametrize("which", ["first", "both"])
def test_policy_rollouts_appended_to_demonstrations_are_refused(
    exported, rollouts, which, tmp_path, capsys
) -> None:
    root = tmp_path / "root"
    shutil.copytree(exported, root)
    given = [rollouts.first] if which == "first" else [rollouts.folder]
    argv = ["export", *map(str, given), "--out", str(root), "--include-incomplete", "--quiet"]
    line = assert_refused(capsys, argv, str(root), [root, rollouts.folder], [])
    assert "policy_command" in line and "intervening" in line and str(rollouts.first) in line
    assert sorted(p.name for p in tmp_path.iterdir()) == ["root"], "a work folder was left"


@pytest.mark.parametrize("weight", ["0", "0.5", "0.99"])
def test_passive_weight_on_a_set_without_corrections_is_refused(
    exported, weight, tmp_path, capsys
) -> None:
    out = tmp_path / "res"
    argv = ["residuals", str(exported), "--backbone", "hold:50", "--out", str(out)]
    line = assert_refused(
        capsys, [*argv, "--passive-weight", weight], "--passive-weight", [exported], [out]
    )
    assert str(exported) in line and "intervening" in line
    assert not any(tmp_path.iterdir())


def test_provenance_is_relative_to_the_dataset_root(rollouts, tmp_path, monkeypatch) -> None:
    # Exported from the recordings' folder with a relative path, read from elsewhere.
    monkeypatch.chdir(rollouts.folder)
    root = tmp_path / "root"
    argv = ["export", rollouts.second.name, "--out", str(root), "--include-incomplete", "--quiet"]
    assert main(argv) == 0
    listing = json.loads((root / SOURCES_FILE).read_text())
    assert listing["paths"] == "root"
    assert listing["episodes"][0]["file"] == os.path.relpath(rollouts.second, root)
    monkeypatch.chdir(tmp_path)
    (entry,) = read_sources(root)
    assert os.path.samefile(entry.file, rollouts.second)


def test_an_older_listing_is_read_as_written(exported, tmp_path) -> None:
    root = tmp_path / "root"
    shutil.copytree(exported, root)
    entries = [
        {"episode_index": e.episode_index, "episode_id": e.episode_id, "file": e.file}
        | {"complete": e.complete, "success_strict": e.success_strict}
        for e in read_sources(exported)
    ]
    (root / SOURCES_FILE).write_text(json.dumps(entries))  # a bare list, as before
    before = snapshot(root)
    assert [e.file for e in read_sources(root)] == [e["file"] for e in entries]
    assert snapshot(root) == before
