"""Viewer: the saved .rrd read back with Rerun's own reader, the plot, bad input."""

from pathlib import Path

import numpy as np
import pytest
from rerun.chunk import RrdReader

from recorder.reader import read_episode
from viewer.view import load_episodes, save_view
from vtb.cli import main

from ..recorder.helpers import record_short, rewrite


@pytest.fixture(scope="module")
def episodes(tmp_path_factory) -> list[Path]:
    folder = tmp_path_factory.mktemp("view")
    paths = [folder / "pump_bottle_000001.mcap", folder / "pump_bottle_000002.mcap"]
    for seed, path in enumerate(paths, start=1):
        record_short(path, seed=seed)
    return paths


def _columns(rrd: Path) -> dict[str, dict]:
    """entity path -> {column name: pylist} merged over chunks."""
    out: dict[str, dict] = {}
    for chunk in RrdReader(rrd).stream():
        batch = chunk.to_record_batch()
        entry = out.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            entry.setdefault(name, []).extend(batch.column(name).to_pylist())
    return out


def test_saved_rrd_holds_the_mcap_values(episodes, tmp_path) -> None:
    rrd = tmp_path / "one.rrd"
    assert main(["view", str(episodes[0]), "--save", str(rrd)]) == 0
    ep = read_episode(episodes[0])
    cols = _columns(rrd)
    root = f"/episodes/{ep.episode_id}"
    for entity in (
        "force/fz_est",
        "force/fz_true",
        "pose/z_desired",
        "pose/z_executed",
        "pose/z_offset",
        "joints/q",
        "joints/tau_ext",
        "leader/feedback_torque",
        "cameras/left",
        "cameras/wrist",
        "scene/tool_desired",
        "scene/tool_executed",
        "events",
        "metadata",
    ):
        assert f"{root}/{entity}" in cols, entity
    force = cols[f"{root}/force/fz_est"]
    assert np.allclose(np.concatenate(force["Scalars:scalars"]), ep.wrench_ext[:, 2])
    seconds = np.array([t.total_seconds() for t in force["time"]])
    assert np.allclose(seconds, ep.time, atol=1e-6)
    stamps = np.array([t.value for t in force["message_log_time"]])  # pandas Timestamps, ns
    assert np.array_equal(stamps, ep.header.start_time_ns + np.round(ep.time * 1e9))
    offset = np.concatenate(cols[f"{root}/pose/z_offset"]["Scalars:scalars"])
    assert np.allclose(offset, ep.pose_desired[:, 2] - ep.pose_executed[:, 2])
    truth = np.concatenate(cols[f"{root}/force/fz_true"]["Scalars:scalars"])
    assert np.allclose(truth, ep.contact_wrench[:, 2])
    assert len(cols[f"{root}/cameras/wrist"]["EncodedImage:blob"]) == len(ep)
    texts = [t for row in cols[f"{root}/events"]["TextLog:text"] for t in row]
    assert any(t.startswith("phase: approach") for t in texts)
    assert "pump_bottle" in cols[f"{root}/metadata"]["TextDocument:text"][0][0]
    assert RrdReader(rrd).blueprints(), "the contact blueprint is saved with the recording"


def test_several_episodes_overlay(episodes, tmp_path) -> None:
    rrd = save_view(load_episodes(episodes), tmp_path / "two.rrd")
    cols = _columns(rrd)
    for path in episodes:
        assert f"/episodes/{path.stem}/force/fz_est" in cols


def test_plot_writes_a_png_once(episodes, tmp_path, capsys) -> None:
    png = tmp_path / "z.png"
    assert main(["plot", *map(str, episodes), "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["plot", str(episodes[0]), "--out", str(png)]) == 2
    assert "already exists" in capsys.readouterr().err


def test_bad_input_gets_one_clear_line(episodes, tmp_path, capsys) -> None:
    junk = tmp_path / "junk.mcap"
    junk.write_text("definitely not mcap")
    assert main(["view", str(junk), "--save", str(tmp_path / "a.rrd")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not an MCAP file" in err[0] and str(junk) in err[0]
    missing = tmp_path / "missing.mcap"
    rewrite(episodes[0], missing, lambda c, m: m, drop_topics=("/follower/wrench_ext",))
    assert main(["view", str(missing), "--save", str(tmp_path / "b.rrd")]) == 2
    assert "missing channels: /follower/wrench_ext" in capsys.readouterr().err
    assert not (tmp_path / "a.rrd").exists() and not (tmp_path / "b.rrd").exists()
    rrd = tmp_path / "c.rrd"
    rrd.write_text("keep me")
    assert main(["view", str(episodes[0]), "--save", str(rrd)]) == 2
    assert rrd.read_text() == "keep me"
