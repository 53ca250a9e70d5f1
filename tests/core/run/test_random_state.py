"""The random streams of a training loop: captured, saved and restored, they draw again what
they drew; a checkpoint without them loads as None; a damaged file is refused by name."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from core.errors import InputFileError
from core.run.random_state import FILE, RandomState


def _draws(gen: torch.Generator, rng: np.random.Generator) -> tuple:
    return torch.rand(3).tolist(), torch.rand(3, generator=gen).tolist(), rng.random(3).tolist()


def test_restored_streams_draw_again_what_they_drew(tmp_path) -> None:
    torch.manual_seed(1)
    gen, rng = torch.Generator().manual_seed(2), np.random.default_rng(3)
    _draws(gen, rng)  # somewhere in the middle of each stream
    RandomState.capture(gen, rng, drawn=5).save(tmp_path)
    first = _draws(gen, rng)
    torch.manual_seed(9)
    gen, rng = torch.Generator().manual_seed(9), np.random.default_rng(9)
    loaded = RandomState.load(tmp_path)
    assert loaded is not None and loaded.drawn == 5
    loaded.restore(gen, rng)
    assert _draws(gen, rng) == first


def test_a_generator_state_taken_earlier_is_kept_as_it_was(tmp_path) -> None:
    gen = torch.Generator().manual_seed(4)
    start = gen.get_state()
    expected = torch.rand(4, generator=gen).tolist()
    state = RandomState.capture(start)  # the generator itself has moved on since
    fresh = torch.Generator()
    state.restore(fresh)
    assert torch.rand(4, generator=fresh).tolist() == expected


def test_a_checkpoint_without_the_file_loads_as_none(tmp_path) -> None:
    assert RandomState.load(tmp_path) is None


@pytest.mark.parametrize(
    "content",
    [
        "{not json",
        json.dumps([1, 2]),
        json.dumps({"generator": None}),
        json.dumps({"torch_global": "%%%"}),
        json.dumps({"torch_global": "AAAA"}),  # valid base64, not a generator's size
        json.dumps({"torch_global": None, "colour": 1}),
    ],
)
def test_a_damaged_file_is_refused_by_name(tmp_path, content: str) -> None:
    (tmp_path / FILE).write_text(content)
    with pytest.raises(InputFileError, match=FILE):
        RandomState.load(tmp_path)


def test_a_negative_count_is_refused(tmp_path) -> None:
    state = RandomState.capture(drawn=0)
    (tmp_path / FILE).write_text(json.dumps({**json.loads(_saved(state, tmp_path)), "drawn": -1}))
    with pytest.raises(InputFileError, match="drawn -1"):
        RandomState.load(tmp_path)


def _saved(state: RandomState, folder) -> str:
    state.save(folder)
    return (folder / FILE).read_text()
