"""The side-by-side runner: a piece starts only after what it needs, a refusal stops what
depends on it and is raised with its message, and a piece may only need earlier ones."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from core.errors import ConfigError, VtbError
from study.methods.side_by_side import Work, run_side_by_side


def mark(folder: Path, name: str, needs: tuple[str, ...], seconds: float) -> None:
    missing = [n for n in needs if not (folder / n).exists()]
    if missing:
        raise VtbError(f"{name} started before {missing}")
    time.sleep(seconds)
    (folder / name).write_text(str(time.time()))


def refuse(folder: Path, name: str) -> None:
    raise VtbError(f"{folder}: {name} refused")


@pytest.mark.parametrize("width", [1, 2])
def test_each_piece_starts_after_what_it_needs(tmp_path, width) -> None:
    def work(name: str, needs: tuple[str, ...] = (), seconds: float = 0.0) -> Work:
        return Work(name, mark, (tmp_path, name, needs, seconds), needs)

    run_side_by_side(
        [work("train a", seconds=1.0), work("train b"), work("eval a", ("train a",))], width
    )
    assert {p.name for p in tmp_path.iterdir()} == {"train a", "train b", "eval a"}


def test_a_refusal_is_raised_and_what_needs_it_never_runs(tmp_path) -> None:
    works = [
        Work("train", refuse, (tmp_path, "train")),
        Work("eval", mark, (tmp_path, "eval", ("train",), 0.0), ("train",)),
    ]
    with pytest.raises(VtbError, match="train refused"):
        run_side_by_side(works, 2)
    assert not (tmp_path / "eval").exists()


def test_a_piece_may_need_only_earlier_pieces() -> None:
    works = [Work("eval", refuse, (), ("train",)), Work("train", refuse, ())]
    with pytest.raises(ConfigError, match="'eval': needs \\['train'\\]"):
        run_side_by_side(works, 2)
