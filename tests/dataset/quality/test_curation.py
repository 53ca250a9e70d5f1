"""``vtb export --where/--exclude``: the curated export loads with lerobot's reader and its
provenance says which recordings were left out and why; a curation keeping none is refused."""

import json

from dataset.quality.inspection import inspect_data
from dataset.sources import SOURCES_FILE, read_excluded, read_sources
from tests.bad_input.refusal import assert_refused
from vtb.cli import main


def test_a_curated_export_round_trips_through_lerobots_reader(recordings, tmp_path, capsys):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    rows = {e.metrics.episode_id: e.metrics for e in inspect_data([recordings]).episodes}
    # Leave out the episode touching first by --where and another by name.
    earliest = min(rows, key=lambda k: rows[k].first_contact)
    threshold = sorted(m.first_contact for m in rows.values())[1] - 1e-3
    others = sorted(set(rows) - {earliest})
    listed = tmp_path / "exclude.txt"
    listed.write_text(f"# hand-picked\n{others[0]} operator slipped\n")
    root = tmp_path / "curated"
    argv = ["export", str(recordings), "--out", str(root), "--include-incomplete", "--quiet"]
    argv += ["--where", f"first_contact > {threshold}", "--exclude", str(listed), "--workers", "1"]
    assert main(argv) == 0
    assert [e.episode_id for e in read_sources(root)] == [others[1]]
    left = {e.episode_id: e.reason for e in read_excluded(root)}
    assert left == {
        earliest: f"fails --where 'first_contact > {threshold}' "
        f"(first_contact={rows[earliest].first_contact})",
        others[0]: f"listed in {listed}: operator slipped",
    }
    stored = json.loads((root / SOURCES_FILE).read_text())["excluded"]
    assert all(not e["file"].startswith("/") for e in stored)  # relative, like the episodes
    ds = LeRobotDataset("local/vtb", root=root, video_backend="pyav")
    assert ds.meta.total_episodes == 1 and ds[0]["recording_id"] == others[1]


def test_a_curation_that_keeps_nothing_is_refused_before_writing(recordings, tmp_path, capsys):
    root = tmp_path / "none"
    base = ["export", str(recordings), "--out", str(root), "--include-incomplete"]
    assert_refused(
        capsys,
        [*base, "--where", "peak_force > 1e6"],
        "the curation keeps none",
        [recordings],
        [root],
    )
    assert_refused(
        capsys, [*base, "--where", "peak_forse > 1"], "unknown metric", [recordings], [root]
    )
    missing = tmp_path / "missing.txt"
    assert_refused(
        capsys,
        [*base, "--exclude", str(missing)],
        "missing.txt: no such file",
        [recordings],
        [root],
    )
    stranger = tmp_path / "stranger.txt"
    stranger.write_text("insert_plug_000009\n")
    assert_refused(
        capsys,
        [*base, "--exclude", str(stranger)],
        "insert_plug_000009 is not among",
        [recordings],
        [root],
    )
