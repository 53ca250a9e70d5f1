"""The click judgement alone: a felt drop while the watched point gives way, and sight."""

from __future__ import annotations

import numpy as np

from teleop.operator.felt_click import VISION_BACKUP, ClickJudge, Role


def _feed(judge: ClickJudge, felt, height, settled=True) -> list[float]:
    """Times (s, 10 ms apart) at which ``judge`` felt a click."""
    clicks = []
    for i, (f, h) in enumerate(zip(felt, height, strict=True)):
        if judge.observe(0.01 * i, f, h, settled) is not None:
            clicks.append(0.01 * i)
    return clicks


PUSH = np.r_[np.full(30, 40.0), np.full(10, 20.0)]
GIVE = np.r_[np.full(30, 0.07), np.full(10, 0.066)]


def test_a_drop_after_a_sustained_push_with_give_is_one_click() -> None:
    judge = ClickJudge(click_drop=3.0, reaction=0.1, role=Role.TELEOPERATION)
    clicks = _feed(judge, PUSH, GIVE)
    assert len(clicks) == 1 and 0.30 <= clicks[0] <= 0.33
    assert judge.click_time == clicks[0]


def test_no_click_without_give_during_touch_down_or_for_a_small_dip() -> None:
    backing_up = np.r_[np.full(30, 0.07), np.full(10, 0.072)]
    assert _feed(ClickJudge(3.0, 0.1, Role.TELEOPERATION), PUSH, backing_up) == []
    assert _feed(ClickJudge(3.0, 0.1, Role.TELEOPERATION), PUSH, GIVE, settled=False) == []
    small = np.r_[np.full(30, 40.0), np.full(10, 36.0)]  # under 25% of the peak
    assert _feed(ClickJudge(3.0, 0.1, Role.TELEOPERATION), small, GIVE) == []


def test_teleoperation_trusts_the_click_and_correction_waits_to_see_it() -> None:
    teleop = ClickJudge(3.0, 0.1, Role.TELEOPERATION)
    correcting = ClickJudge(3.0, 0.1, Role.CORRECTION)
    (t,) = _feed(teleop, PUSH, GIVE)
    _feed(correcting, PUSH, GIVE)
    assert not teleop.complete(t + 0.05, False)  # still reacting
    assert teleop.complete(t + 0.1, False)
    assert not correcting.complete(t + 0.1, False)
    assert correcting.complete(t + 0.2, True)  # seen done: the click was real
    # Never seen done: after the backup time the click is dismissed and the press goes on.
    doubting = ClickJudge(3.0, 0.1, Role.CORRECTION)
    _feed(doubting, PUSH, GIVE)
    assert not doubting.complete(t + VISION_BACKUP + 0.01, False)
    assert doubting.click_time is None


def test_sight_alone_completes_after_the_backup_time_and_reset_forgets() -> None:
    judge = ClickJudge(3.0, 0.1, Role.TELEOPERATION)
    assert not judge.complete(1.0, True)
    assert not judge.complete(1.0 + VISION_BACKUP - 0.01, True)
    assert judge.complete(1.0 + VISION_BACKUP, True)
    _feed(judge, PUSH, GIVE)
    judge.reset()
    assert judge.click_time is None and judge.remembered == 0
    assert not judge.complete(5.0, True)  # the sight timer starts again
