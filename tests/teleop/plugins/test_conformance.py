"""``vtb tasks check``: the built-in tasks pass, the fifth task passes, and planted faults are
caught by the property they break, naming the seed."""

from __future__ import annotations

from pathlib import Path

import pytest

from teleop.taskdev.check_report import CheckConfig, Property, Verdict
from teleop.taskdev.conformance import check_task
from teleop.tasks.registry import TASKS, TaskRegistry
from tests.teleop.plugins.fakes import PeekingPlan, ReplayBeaten, WeakOperator

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "vtb_touch_latch"


@pytest.mark.parametrize("name", TASKS.names())
def test_every_registered_task_passes_on_two_seeds(name: str) -> None:
    report = check_task(lambda: TASKS.create(name), CheckConfig(seeds=2))
    assert report.passed, "\n".join(f.line() for f in report.failures)
    # two seeds are too few to judge the replay: said, not passed
    assert report.verdict(Property.VARIATION_MATTERS) is Verdict.SKIP


def test_a_plan_that_reads_a_hidden_value_is_caught() -> None:
    report = check_task(PeekingPlan, CheckConfig(seeds=2))
    failures = [f for f in report.failures if f.prop is Property.PLAN_VISIBLE]
    assert [f.seed for f in failures] == [200000, 200001]
    assert "force_max" in failures[0].detail
    assert report.verdict(Property.OPERATOR) is Verdict.PASS  # it is only the plan


def test_an_operator_that_fails_is_caught_per_seed() -> None:
    report = check_task(WeakOperator, CheckConfig(seeds=2))
    failures = [f for f in report.failures if f.prop is Property.OPERATOR]
    assert [f.seed for f in failures] == [200000, 200001]
    assert "strict on 0/2 seeds (needs 2)" in failures[0].line()
    assert report.verdict(Property.PLAN_VISIBLE) is Verdict.PASS


def test_a_variation_a_replay_beats_is_caught() -> None:
    report = check_task(ReplayBeaten, CheckConfig(seeds=3, min_replays=2))
    (failure,) = report.failures
    assert failure.prop is Property.VARIATION_MATTERS and failure.seed == 200000
    assert "succeeded on 2/2 seeds" in failure.detail


def test_the_fifth_task_passes(monkeypatch) -> None:
    monkeypatch.syspath_prepend(str(EXAMPLE))
    task = TaskRegistry().create("vtb_touch_latch.task:TouchLatchBox")
    # two seeds keep this under the test budget; the replay is judged on five seeds by the
    # package's own tests (examples/vtb_touch_latch/tests) and on 11 in docs/your-own-task.md
    report = check_task(type(task), CheckConfig(seeds=2))
    assert report.passed, "\n".join(f.line() for f in report.failures)
