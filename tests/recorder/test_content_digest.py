"""An episode's content digest: the same for two recordings of one seed made at different wall
clocks (whose bytes differ), different for another seed or one changed sample."""

import dataclasses

import numpy as np

from recorder.content_digest import content_digest
from recorder.reader import read_episode

from .helpers import record_short


def test_the_stamp_changes_the_bytes_not_the_digest(tmp_path, monkeypatch) -> None:
    a, b, other = tmp_path / "a.mcap", tmp_path / "b.mcap", tmp_path / "c.mcap"
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    record_short(a, seed=3)
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1800000000")
    record_short(b, seed=3)
    record_short(other, seed=4)
    assert a.read_bytes() != b.read_bytes()
    assert content_digest(a) == content_digest(b)
    assert content_digest(a) != content_digest(other)


def test_one_sample_of_one_channel_changes_it(tmp_path) -> None:
    path = tmp_path / "a.mcap"
    record_short(path, seed=3)
    ep = read_episode(path)
    assert content_digest(ep) == content_digest(path)
    wrench = ep.wrench_ext.copy()
    wrench[len(wrench) // 2, 2] += 1e-9
    assert content_digest(dataclasses.replace(ep, wrench_ext=wrench)) != content_digest(ep)
    frames = {k: list(v) for k, v in ep.images.items()}
    camera = sorted(frames)[0]
    frames[camera][0] = frames[camera][0][:-1] + b"\x00"
    assert content_digest(dataclasses.replace(ep, images=frames)) != content_digest(ep)
    assert np.array_equal(read_episode(path).wrench_ext, ep.wrench_ext)  # the file is as it was
