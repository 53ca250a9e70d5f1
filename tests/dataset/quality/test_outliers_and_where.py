"""Outlier flags by the IQR rule, and the --where language."""

import pytest

from core.errors import ConfigError
from dataset.quality.inspection import inspect_signals
from dataset.quality.where import matches, names_in, parse_where
from tests.dataset.quality.synthetic import press


def _pool(long: float = 31.0):
    """Six 12 s episodes and one of ``long`` s."""
    signals = [press(duration=12.0 + 0.2 * i, episode_id=f"ep_{i}") for i in range(6)]
    return [*signals, press(duration=long, episode_id="ep_long")]


def test_the_long_episode_is_flagged_and_explained_in_words() -> None:
    inspection = inspect_signals(_pool(), iqr=1.5)
    flagged = {e.metrics.episode_id: e.flags for e in inspection.episodes if e.flags}
    assert set(flagged) == {"ep_long"}
    (flag,) = [f for f in flagged["ep_long"] if f.metric == "duration"]
    assert flag.side == "high" and flag.value == pytest.approx(31.0, abs=0.05)
    assert flag.text.startswith("duration 31 s: longest 15% (median 12.6 s, fence ")


def test_the_multiplier_moves_the_fence() -> None:
    loose = inspect_signals(_pool(long=14.5), iqr=1.5)
    strict = inspect_signals(_pool(long=14.5), iqr=100.0)
    assert "duration" in loose.episodes[-1].flag_names
    assert strict.episodes[-1].flags == ()


def test_too_few_episodes_get_no_flags() -> None:
    few = inspect_signals(_pool()[-3:], iqr=1.5)
    assert all(e.flags == () for e in few.episodes)


@pytest.mark.parametrize("k", [0.0, -1.0, float("nan")])
def test_a_bad_multiplier_is_refused(k) -> None:
    with pytest.raises(ConfigError, match="--iqr must be a positive number"):
        inspect_signals(_pool(), iqr=k)


ROW = {
    "strict": True,
    "peak_force": 55.0,
    "flags": ("duration",),
    "operator": "script",
    "overshoot": None,
}


@pytest.mark.parametrize(
    ("expr", "expected"),
    [
        ("strict and not flags", False),
        ("strict and flags", True),
        ('"duration" in flags', True),
        ('"chatter" in flags', False),
        ("peak_force < 60", True),
        ("peak_force >= 60 or strict", True),
        ("not (peak_force < 60 and strict)", False),
        ('operator == "script"', True),
        ("overshoot < 5", False),  # unknown: every comparison is false
        ("not overshoot", True),
        ("peak_force > 5e1", True),
    ],
)
def test_where_expressions(expr, expected) -> None:
    row = {name: None for name in ("task",)} | ROW
    assert matches(parse_where(expr), row) is expected


@pytest.mark.parametrize(
    ("expr", "problem"),
    [
        ("peak_forc < 60", "unknown metric 'peak_forc'; known: episode_id"),
        ("__import__('os').system('true')", 'cannot read ".system'),
        ("__import__('os')", "unknown metric '__import__'"),
        ("strict and", "ends too early"),
        ("(strict", "ends too early"),
        ("strict strict", "unexpected 'strict'"),
        ("peak_force < ; 3", "cannot read ';"),
        ("", "empty expression"),
    ],
)
def test_bad_where_expressions_are_one_line(expr, problem) -> None:
    with pytest.raises(ConfigError, match="--where") as info:
        parse_where(expr)
    assert problem in str(info.value) and "\n" not in str(info.value)


def test_names_in_lists_what_an_expression_reads() -> None:
    assert names_in(parse_where("strict and not flags or peak_force > 3 and strict")) == [
        "strict",
        "flags",
        "peak_force",
    ]
