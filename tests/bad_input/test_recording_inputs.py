"""Bad input to ``vtb record``, ``teleop``, ``verify``, ``recover``, ``view``, ``plot`` and
``export``: refused before any work, one line naming the file or flag, nothing left behind.
Leftovers of interrupted recordings and exports are explained; ``export --quiet`` is silent;
``view`` and ``plot`` say when an episode is not whole (issue 12, classes 1, 6 and 7)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from dataset.export import export
from dataset.export_leftovers import BUILDING, REPLACED, clean_leftovers, work_folder
from recorder.metadata import FINAL_RECORD
from recorder.reader import read_episode
from recorder.record import record_episode
from teleop.session import Episode
from teleop.tasks.registry import TASKS
from tests.bad_input.refusal import Case, assert_refused, snapshot
from tests.recorder.helpers import SHORT, keep_all, rewrite
from viewer.completeness import dataset_episode_incompleteness
from vtb.cli import main

REPO = Path(__file__).parents[2]
TASK_LIST = f"'nope'; known: {', '.join(sorted(TASKS.names()))}"
"""An unknown task's message lists every registered one."""


def _dead_pid() -> int:
    """The id of a process that has exited (what a killed export leaves in its folder names)."""
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


def _record(path: Path, seed: int):
    with Episode("pump_bottle", seed, SHORT) as episode:
        return record_episode(episode, path)


@pytest.fixture(scope="module")
def rx(tmp_path_factory) -> SimpleNamespace:
    """Two short recordings (one cut into a ``.partial``), damaged copies, a finished copy,
    a leftover partial, a tiny export (built over a dead export's half-built folder), a folder
    claimed by a running export, a file and an empty folder."""
    base = tmp_path_factory.mktemp("recording_inputs")
    good = base / "pump_bottle_000001.mcap"
    summary = _record(good, 1)
    second = base / "pump_bottle_000002.mcap"
    _record(second, 2)
    cut = base / "pump_bottle_000002.mcap.partial"
    cut.write_bytes(second.read_bytes()[: second.stat().st_size // 2])
    second.unlink()
    finished = base / "finished.mcap"
    rewrite(good, finished, keep_all, metadata={FINAL_RECORD: {"finished": "true"}})
    no_wrench = base / "no_wrench.mcap"
    rewrite(good, no_wrench, keep_all, drop_topics=("/follower/wrench_ext",))
    early = base / "early.mcap.partial"
    early.write_bytes(good.read_bytes()[:2000])  # inside the first chunk
    junk = base / "junk.mcap"
    junk.write_bytes(b"not an MCAP file\n" * 20)
    empty = base / "empty.mcap"
    empty.write_bytes(b"")
    left = base / "left"
    left.mkdir()
    leftover = left / "pump_bottle_000000.mcap.partial"
    leftover.write_bytes(cut.read_bytes())
    none = base / "no_episodes"
    none.mkdir()
    afile = base / "a_file"
    afile.write_text("not a folder")
    dead = _dead_pid()
    root = base / "root"
    stale = work_folder(root, BUILDING, dead)
    (stale / "meta").mkdir(parents=True)
    (stale / "meta" / "info.json").write_text("{")  # what a kill mid-build leaves
    export_log: list[str] = []
    export([good, cut], root, include_incomplete=True, log=export_log.append, progress=False)
    busy = base / "busy"
    claimed = work_folder(busy, BUILDING, os.getppid())  # a live process: pytest's parent
    claimed.mkdir()
    (claimed / "keep").write_text("in use")
    return SimpleNamespace(
        base=base,
        good=good,
        summary=summary,
        cut=cut,
        finished=finished,
        no_wrench=no_wrench,
        early=early,
        junk=junk,
        empty=empty,
        left=left,
        leftover=leftover,
        none=none,
        afile=afile,
        dead=dead,
        root=root,
        stale=stale,
        export_log=export_log,
        busy=busy,
    )


def _rec(rx, *extra: str, out=None) -> list[str]:
    return [
        "record",
        "--out",
        str(out or rx.tmp / "r"),
        "--camera-size",
        "64x48",
        "--quiet",
        *extra,
    ]


def _view(rx, *inputs, save=None, extra=()) -> list[str]:
    return ["view", *map(str, inputs), "--save", str(save or rx.tmp / "v.rrd"), *extra]


def _plot(rx, *inputs, out=None) -> list[str]:
    return ["plot", *map(str, inputs), "--out", str(out or rx.tmp / "p.png")]


def _export(rx, *inputs, out=None, extra=("--include-incomplete",)) -> list[str]:
    return ["export", *map(str, inputs), "--out", str(out or rx.tmp / "ds"), *extra]


def _dataset(rx, *extra: str) -> list[str]:
    return ["view", "--dataset", str(rx.root), "--save", str(rx.tmp / "d.rrd"), *extra]


RECORD = [
    Case("episodes-0", lambda rx: _rec(rx, "--episodes", "0"), lambda rx: "--episodes"),
    Case("episodes-neg", lambda rx: _rec(rx, "--episodes", "-3"), lambda rx: "--episodes"),
    Case("workers-0", lambda rx: _rec(rx, "--workers", "0"), lambda rx: "--workers"),
    Case("seed-neg", lambda rx: _rec(rx, "--seed", "-1"), lambda rx: "--seed"),
    Case("unknown-task", lambda rx: _rec(rx, "--task", "nope"), lambda rx: TASK_LIST),
    Case("camera-size", lambda rx: _rec(rx, "--camera-size", "8x8"), lambda rx: "8x8"),
    Case("out-is-file", lambda rx: _rec(rx, out=rx.afile), lambda rx: f"--out {rx.afile}"),
    Case("out-under-file", lambda rx: _rec(rx, out=rx.afile / "d"), lambda rx: "is a file"),
]

TELEOP = [
    Case("episodes-0", lambda rx: ["teleop", "--episodes", "0"], lambda rx: "--episodes"),
    Case("seed-neg", lambda rx: ["teleop", "--seed", "-2"], lambda rx: "--seed"),
    Case("unknown-task", lambda rx: ["teleop", "--task", "nope"], lambda rx: TASK_LIST),
]

VERIFY = [
    Case("missing", lambda rx: ["verify", str(rx.tmp / "x.mcap")], lambda rx: "x.mcap"),
    Case("no-episodes", lambda rx: ["verify", str(rx.none)], lambda rx: str(rx.none)),
]


def _recover(rx, source, out=None) -> list[str]:
    return ["recover", str(source), "-o", str(out or rx.tmp / "r.mcap")]


RECOVER = [
    Case("not-mcap", lambda rx: _recover(rx, rx.junk), lambda rx: f"{rx.junk}: not an MCAP"),
    Case("empty-file", lambda rx: _recover(rx, rx.empty), lambda rx: str(rx.empty)),
    Case("cut-first-chunk", lambda rx: _recover(rx, rx.early), lambda rx: str(rx.early)),
    Case("missing", lambda rx: _recover(rx, rx.tmp / "x.mcap"), lambda rx: "x.mcap"),
    Case("folder", lambda rx: _recover(rx, rx.none), lambda rx: str(rx.none)),
    Case("out-exists", lambda rx: _recover(rx, rx.cut, rx.afile), lambda rx: str(rx.afile)),
    Case("out-is-input", lambda rx: _recover(rx, rx.cut, rx.cut), lambda rx: str(rx.cut)),
    Case(
        "out-parent-file",
        lambda rx: _recover(rx, rx.cut, rx.afile / "r.mcap"),
        lambda rx: f"{rx.afile} is a file",
    ),
]

VIEW = [
    Case("not-mcap", lambda rx: _view(rx, rx.junk), lambda rx: f"{rx.junk}: not an MCAP"),
    Case("empty-file", lambda rx: _view(rx, rx.empty), lambda rx: str(rx.empty)),
    Case("cut-first-chunk", lambda rx: _view(rx, rx.early), lambda rx: str(rx.early)),
    Case(
        "missing-channel",
        lambda rx: _view(rx, rx.no_wrench),
        lambda rx: f"{rx.no_wrench}: missing channels: /follower/wrench_ext",
    ),
    Case("missing", lambda rx: _view(rx, rx.tmp / "x.mcap"), lambda rx: "x.mcap"),
    Case("no-episodes", lambda rx: _view(rx, rx.none), lambda rx: str(rx.none)),
    Case("save-exists", lambda rx: _view(rx, rx.good, save=rx.afile), lambda rx: str(rx.afile)),
    Case(
        "save-parent-file",
        lambda rx: _view(rx, rx.good, save=rx.afile / "v.rrd"),
        lambda rx: f"{rx.afile} is a file",
    ),
    Case("files-and-dataset", lambda rx: _dataset(rx, str(rx.good)), lambda rx: "not both"),
    Case("dataset-serve", lambda rx: [*_dataset(rx)[:3], "--serve"], lambda rx: "--serve"),
    Case(
        "dataset-missing",
        lambda rx: ["view", "--dataset", str(rx.tmp / "none"), "--save", str(rx.tmp / "d.rrd")],
        lambda rx: "none: no such folder",
    ),
    Case(
        "dataset-not-lerobot",
        lambda rx: ["view", "--dataset", str(rx.none), "--save", str(rx.tmp / "d.rrd")],
        lambda rx: f"{rx.none}: not a LeRobot dataset",
    ),
    Case("episode-neg", lambda rx: _dataset(rx, "--episode", "-1"), lambda rx: "--episode"),
    Case("episode-range", lambda rx: _dataset(rx, "--episode", "2"), lambda rx: "0..1"),
]

PLOT = [
    Case("not-mcap", lambda rx: _plot(rx, rx.junk), lambda rx: f"{rx.junk}: not an MCAP"),
    Case("missing-channel", lambda rx: _plot(rx, rx.no_wrench), lambda rx: str(rx.no_wrench)),
    Case("missing", lambda rx: _plot(rx, rx.tmp / "x.mcap"), lambda rx: "x.mcap"),
    Case("no-episodes", lambda rx: _plot(rx, rx.none), lambda rx: str(rx.none)),
    Case("out-exists", lambda rx: _plot(rx, rx.good, out=rx.afile), lambda rx: str(rx.afile)),
    Case(
        "out-parent-file",
        lambda rx: _plot(rx, rx.good, out=rx.afile / "p.png"),
        lambda rx: f"{rx.afile} is a file",
    ),
]

EXPORT = [
    Case("missing", lambda rx: _export(rx, rx.tmp / "x.mcap"), lambda rx: "x.mcap"),
    Case("no-episodes", lambda rx: _export(rx, rx.none), lambda rx: str(rx.none)),
    Case("not-mcap", lambda rx: _export(rx, rx.junk), lambda rx: f"{rx.junk}: not an MCAP"),
    Case("cut-first-chunk", lambda rx: _export(rx, rx.early), lambda rx: str(rx.early)),
    Case(
        "missing-channel",
        lambda rx: _export(rx, rx.no_wrench),
        lambda rx: f"{rx.no_wrench}: missing channels",
    ),
    Case(
        "failed-only", lambda rx: _export(rx, rx.good, extra=()), lambda rx: "--include-incomplete"
    ),
    Case(
        "out-parent-file",
        lambda rx: _export(rx, rx.good, out=rx.afile / "ds"),
        lambda rx: f"{rx.afile} is a file",
    ),
    Case("out-is-file", lambda rx: _export(rx, rx.good, out=rx.afile), lambda rx: str(rx.afile)),
    Case(
        "out-not-dataset",
        lambda rx: _export(rx, rx.good, out=rx.none),
        lambda rx: f"{rx.none}: exists but is not a LeRobot dataset",
    ),
    Case(
        "out-being-exported",
        lambda rx: _export(rx, rx.good, out=rx.busy),
        lambda rx: f"another export into it is running (pid {os.getppid()}",
    ),
    Case(
        "state-layout-differs",
        lambda rx: _export(rx, rx.good, out=rx.root, extra=("--state-with-force",)),
        lambda rx: "--state-with-force",
    ),
]

TABLE = [
    pytest.param(c, id=f"{name}-{c.id}")
    for name, cases in (
        ("record", RECORD),
        ("teleop", TELEOP),
        ("verify", VERIFY),
        ("recover", RECOVER),
        ("view", VIEW),
        ("plot", PLOT),
        ("export", EXPORT),
    )
    for c in cases
]


@pytest.mark.parametrize("case", TABLE)
def test_recording_command_refuses(case: Case, rx, tmp_path, capsys) -> None:
    rx.tmp = tmp_path
    assert_refused(capsys, case.argv(rx), case.names(rx), [rx.base], case.absent(rx))
    assert not any(tmp_path.iterdir()), "an output was created"


@pytest.mark.parametrize(
    ("name", "problem"),
    [
        ("junk", "not an MCAP file"),
        ("empty", "empty file"),
        ("early", "before its first complete chunk"),
        ("no_wrench", "missing channels: /follower/wrench_ext"),
    ],
)
def test_verify_fails_each_damaged_file_in_its_row(rx, name, problem, capsys) -> None:
    path = getattr(rx, name)
    before = snapshot(rx.base)
    assert main(["verify", str(rx.good), str(path)]) == 1
    captured = capsys.readouterr()
    row = next(line for line in captured.out.splitlines() if str(path) in line)
    assert row.startswith(f"FAIL {path}: ") and problem in row, row
    assert "1 of 2 files pass" in captured.out
    assert captured.err == "" and "Traceback" not in captured.out
    assert snapshot(rx.base) == before


def test_a_leftover_partial_says_how_to_recover_it_and_the_advice_works(rx, capsys) -> None:
    line = assert_refused(
        capsys, _rec(rx, out=rx.left), str(rx.leftover), [rx.base], [rx.left / "x.mcap"]
    )
    advice = re.search(r"`vtb (recover [^`]+)`", line)
    assert advice is not None and "remove it" in line, line
    argv = advice.group(1).split()
    rescued = Path(argv[-1])
    assert rescued.parent == rx.left and not rescued.exists()
    try:
        assert main(argv) == 0
        episode = read_episode(rescued, images=False)
        assert len(episode) > 0 and not episode.complete
    finally:
        rescued.unlink(missing_ok=True)


def test_record_reports_the_size_on_disk(rx) -> None:
    assert rx.summary.megabytes == rx.good.stat().st_size / 1e6


def test_a_half_built_export_is_reported_and_removed(rx) -> None:
    assert not rx.stale.exists()
    removed = [line for line in rx.export_log if str(rx.stale) in line]
    assert len(removed) == 1 and "half-built" in removed[0], rx.export_log
    assert (rx.root / "meta/info.json").is_file()
    assert not list(rx.base.glob(".root.*"))


def test_a_dataset_moved_aside_by_a_killed_export_is_moved_back(rx, tmp_path) -> None:
    root = tmp_path / "ds"
    aside = work_folder(root, REPLACED, rx.dead)
    shutil.copytree(rx.root, aside)
    half = work_folder(root, BUILDING, rx.dead)
    half.mkdir()
    lines: list[str] = []
    clean_leftovers(root, lines.append)
    assert not aside.exists() and not half.exists()
    assert len(lines) == 2 and "moved back" in lines[0] and "half-built" in lines[1], lines

    def relative(folder: Path) -> dict[str, str]:
        return {str(Path(k).relative_to(folder)): v for k, v in snapshot(folder).items()}

    assert relative(root) == relative(rx.root)
    shutil.copytree(rx.root, aside)  # killed after the new ROOT moved in: the old one goes
    lines.clear()
    clean_leftovers(root, lines.append)
    assert not aside.exists() and relative(root) == relative(rx.root)
    assert len(lines) == 1 and "replaced" in lines[0]


@pytest.mark.parametrize(
    ("argv", "note"),
    [
        (lambda rx: _view(rx, rx.cut), "incomplete episode: its recording never finished"),
        (lambda rx: _plot(rx, rx.good), "truncated episode: it hit its time limit"),
        (lambda rx: _view(rx, rx.finished), None),
        (lambda rx: _dataset(rx, "--episode", "1"), "exported from an unfinished recording"),
    ],
    ids=["view-partial", "plot-time-limit", "view-whole", "view-dataset-partial"],
)
def test_view_and_plot_say_when_an_episode_is_not_whole(rx, tmp_path, capsys, argv, note):
    rx.tmp = tmp_path
    args = argv(rx)
    capsys.readouterr()
    assert main(args) == 0
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    out = Path(args[args.index("--save" if "--save" in args else "--out") + 1])
    assert out.is_file()
    if note is None:
        assert err == []
    else:
        assert len(err) == 1 and err[0].startswith(f"vtb {args[0]}: warning: "), err
        assert note in err[0], err
    assert dataset_episode_incompleteness(rx.root, 0) == ""  # a whole episode: nothing said


FRESH_SCRIPT = """
import json, sys
from vtb.cli import main
for argv in json.loads(sys.argv[1]):
    assert main(argv) == 2, argv
sys.exit(3 if "lerobot" in sys.modules else 0)
"""


def test_refusals_return_before_lerobot_is_imported(tmp_path) -> None:
    """In a fresh process (this session's own imports do not count), refusals of a missing
    input or dataset return before lerobot is imported (seconds), each with its one line."""
    refusals = [
        ["export", str(tmp_path / "x.mcap"), "--out", str(tmp_path / "a")],
        ["view", "--dataset", str(tmp_path / "none"), "--save", str(tmp_path / "v.rrd")],
        [
            *("residuals", str(tmp_path / "none"), "--backbone", f"lerobot:{tmp_path}"),
            *("--out", str(tmp_path / "res")),
        ],
    ]
    done = subprocess.run(
        [sys.executable, "-c", FRESH_SCRIPT, json.dumps(refusals)],
        cwd=REPO,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode != 3, "lerobot was imported before a refusal"
    assert done.returncode == 0, done.stderr
    lines = done.stderr.splitlines()
    assert [line.split(":")[0] for line in lines] == ["vtb export", "vtb view", "vtb residuals"]
    assert all(": error: " in line for line in lines) and done.stdout == "", lines
    assert not any(tmp_path.iterdir())


def test_a_quiet_export_prints_nothing(rx, tmp_path, capfd) -> None:
    """Not a line from vtb, the encoder (libx264 prints its statistics through FFmpeg's own
    callback, at the file descriptor), Hugging Face datasets' progress bars or lerobot."""
    root = tmp_path / "quiet"
    capfd.readouterr()
    assert (
        main(["export", str(rx.good), "--out", str(root), "--include-incomplete", "--quiet"]) == 0
    )
    captured = capfd.readouterr()
    assert (captured.out, captured.err) == ("", "")
    assert (root / "meta/info.json").is_file()
    assert (
        main(["export", str(rx.good), "--out", str(tmp_path / "loud"), "--include-incomplete"]) == 0
    )
    assert "added 1 episodes" in capfd.readouterr().out  # without --quiet: the summary
