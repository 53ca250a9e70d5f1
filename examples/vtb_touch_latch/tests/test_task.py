"""The touch-latch task passes the studio's conformance check and opens only after letting go."""

from vtb_touch_latch.task import POP, TouchLatchBox

from teleop.session import Episode
from teleop.taskdev.check_report import CheckConfig
from teleop.taskdev.conformance import check_task


def test_the_task_passes_the_conformance_check() -> None:
    report = check_task(TouchLatchBox, CheckConfig(seeds=5))
    assert report.passed, "\n".join(f.line() for f in report.failures)


def test_the_lid_opens_only_after_the_hand_lets_go() -> None:
    with Episode(TouchLatchBox(), 1000, render=False) as episode:
        lid = int(episode.model.jnt_qposadr[episode.model.joint("lid").id])
        phases_when_strict = set()
        for sample in episode.samples():
            if sample.progress.strict:
                phases_when_strict.add(sample.phase)
        assert episode.result is not None and episode.result.success_strict
        assert episode.follower.data.qpos[lid] > 0.8 * POP
    assert "regulate" not in phases_when_strict  # still pressing, it is not open yet
