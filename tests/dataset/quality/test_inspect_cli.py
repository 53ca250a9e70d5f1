"""``vtb inspect`` on the shared recordings and their export: outputs, agreement between the
two sources, bad input refused in one line with nothing written, the delete command."""

import csv
import json
import shutil

import pytest

from dataset.features import WRENCH
from dataset.quality.edit_command import delete_plan
from dataset.quality.inspection import inspect_data
from tests.bad_input.refusal import assert_refused
from vtb.cli import main


def test_inspect_writes_the_table_json_and_csv(recordings, tmp_path, capsys) -> None:
    out_json, out_csv = tmp_path / "q.json", tmp_path / "q.csv"
    argv = ["inspect", str(recordings), "--json", str(out_json), "--csv", str(out_csv)]
    assert main(argv) == 0
    table = capsys.readouterr().out
    assert table.splitlines()[0].split()[:3] == ["episode", "strict", "loose"]
    assert "3 episodes, 0 flagged (IQR rule, k = 1.5)" in table
    data = json.loads(out_json.read_text())
    ids = [e["episode_id"] for e in data["episodes"]]
    assert ids == [f"pump_bottle_00000{s}" for s in (1, 2, 3)]
    first = data["episodes"][0]
    assert first["task"] == "pump_bottle" and first["required_force"] > 0
    assert first["first_contact"] is not None and first["contact_time"] > 0
    assert data["units"]["peak_force"] == "N"
    rows = list(csv.DictReader(out_csv.open()))
    assert [r["episode_id"] for r in rows] == ids
    assert float(rows[0]["peak_force"]) == pytest.approx(first["peak_force"])


def test_an_export_gives_the_metrics_its_recordings_give(recordings, exported) -> None:
    from_files = inspect_data([recordings / f"pump_bottle_00000{s}.mcap" for s in (1, 2)])
    from_export = inspect_data([exported])
    for a, b in zip(from_files.episodes, from_export.episodes, strict=True):
        ma, mb = a.metrics, b.metrics
        assert ma.episode_id == mb.episode_id
        assert mb.index is not None and mb.required_force is None
        assert mb.required_note == "an export holds no hidden parameters"
        assert mb.peak_force == pytest.approx(ma.peak_force, rel=1e-4)  # float32 columns
        assert mb.first_contact == pytest.approx(ma.first_contact, abs=1e-3)
        assert mb.contact_time == pytest.approx(ma.contact_time, abs=1e-3)
        assert mb.duration == pytest.approx(ma.duration, abs=0.05)
        assert mb.strict == ma.strict


@pytest.fixture
def bad(recordings, exported, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    source = (recordings / "pump_bottle_000001.mcap").read_bytes()
    (damaged / "pump_bottle_000001.mcap").write_bytes(source[: len(source) // 2])
    partial = tmp_path / "partial"
    partial.mkdir()
    shutil.copy(recordings / "pump_bottle_000002.mcap", partial / "pump_bottle_000002.mcap.partial")
    garbage = tmp_path / "garbage"
    garbage.mkdir()
    (garbage / "x.mcap").write_bytes(b"not an mcap file")
    forceless = tmp_path / "forceless"
    shutil.copytree(exported, forceless)
    info = json.loads((forceless / "meta/info.json").read_text())
    del info["features"][WRENCH]
    (forceless / "meta/info.json").write_text(json.dumps(info))
    return dict(empty=empty, damaged=damaged, partial=partial, garbage=garbage, forceless=forceless)


@pytest.mark.parametrize(
    ("case", "extra", "names"),
    [
        ("empty", [], "no episode files"),
        ("damaged", [], "pump_bottle_000001.mcap: an incomplete recording"),
        ("partial", [], "pump_bottle_000002.mcap.partial: an unfinished recording"),
        ("garbage", [], "x.mcap"),
        ("forceless", [], "export without the force and pose columns observation.wrench"),
        ("recordings", ["--where", "peak_forse > 3"], "unknown metric 'peak_forse'"),
        ("recordings", ["--where", "peak_force > 1e6"], "keeps no episode of 3"),
        ("recordings", ["--iqr", "0"], "--iqr must be a positive number"),
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(
    bad, recordings, tmp_path, capsys, case, extra, names
) -> None:
    data = recordings if case == "recordings" else bad[case]
    out = tmp_path / "out.json"
    argv = ["inspect", str(data), "--json", str(out), *extra]
    assert_refused(capsys, argv, names, [data], [out])


def test_damaged_recordings_are_read_when_asked(bad, capsys) -> None:
    assert main(["inspect", str(bad["damaged"]), "--include-incomplete"]) == 0
    assert "pump_bottle_000001" in capsys.readouterr().out


def test_the_delete_command_runs_in_lerobot_and_the_result_loads(exported, tmp_path, capsys):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from lerobot.scripts.lerobot_edit_dataset import edit_dataset

    new_root = tmp_path / "curated"
    argv = ["inspect", str(exported), "--where", "index == 1", "--delete-command"]
    assert main([*argv, "--new-root", str(new_root)]) == 0
    printed = capsys.readouterr().out.strip()
    plan = delete_plan(exported, [0], 2, new_root=new_root)
    assert printed == plan.command()
    assert "--operation.type=delete_episodes" in printed and "[0]" in printed
    edit_dataset(plan.config())
    ds = LeRobotDataset("local/vtb_curated", root=new_root, video_backend="pyav")
    assert ds.meta.total_episodes == 1
    assert ds[0]["recording_id"] == "pump_bottle_000002"
    assert tuple(ds[0]["observation.images.left"].shape) == (3, 48, 64)
    assert exported.exists()  # lerobot wrote a new root; the export stays


def test_a_delete_command_that_deletes_all_or_none_is_refused(exported, capsys) -> None:
    base = ["inspect", str(exported), "--delete-command"]
    assert_refused(capsys, [*base, "--where", "index > 5"], "keeps no episode", [exported], [])
    assert_refused(capsys, base, "no episode to delete", [exported], [])
