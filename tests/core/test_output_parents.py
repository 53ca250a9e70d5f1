"""Outputs make their parent folders; a command refused afterwards takes back the ones it made
while they are still empty, and keeps the ones that hold something."""

from __future__ import annotations

import pytest

from core.errors import ConfigError, require_output
from core.output_parents import forget_made, remove_made_if_empty
from tests.bad_input.refusal import assert_refused


def test_require_output_makes_the_missing_parents(tmp_path) -> None:
    out = tmp_path / "a" / "b" / "x.json"
    assert require_output("--json", out) == out
    assert out.parent.is_dir() and not out.exists()
    forget_made()


def test_a_refusal_takes_back_only_the_empty_folders(tmp_path) -> None:
    require_output("--json", tmp_path / "a" / "b" / "x.json")
    (tmp_path / "a" / "keep.txt").write_text("kept")
    remove_made_if_empty()
    assert not (tmp_path / "a" / "b").exists()
    assert (tmp_path / "a" / "keep.txt").read_text() == "kept"


def test_a_parent_that_is_a_file_is_refused(tmp_path) -> None:
    (tmp_path / "f").write_text("")
    with pytest.raises(ConfigError, match="is a file"):
        require_output("--out", tmp_path / "f" / "sub" / "x")


def test_a_refused_command_leaves_no_folder_it_made(tmp_path, capsys) -> None:
    json_path = tmp_path / "new" / "deeper" / "e.json"
    argv = ["eval", "--task", "pump_bottle", "--backbone", "nope:1", "--trials", "1"]
    argv += ["--json", str(json_path), "--out", str(tmp_path / "new2" / "trials")]
    # the backbone is read after both outputs are checked (and their parents made)
    assert_refused(capsys, argv, "nope", [], [tmp_path / "new", tmp_path / "new2"])
