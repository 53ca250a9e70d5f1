"""The pump and the plug click before their end stop, and the operator releases on the felt
click, not on sight."""

import numpy as np
import pytest

from teleop.operator import GiveWay, Phase, ScriptedOperator
from teleop.operator_plan import OperatorPlan
from teleop.session import Episode
from teleop.tasks.spring_slide import SpringSlide


def test_the_slide_resistance_rises_clicks_and_stays_low() -> None:
    slide = SpringSlide(stroke=0.015, preload=20.0, peak_force=35.0, click_travel=0.004)
    depths = np.linspace(0.0, slide.click_depth, 50)
    rising = [slide.resistance(d) for d in depths]
    assert rising[0] == pytest.approx(20.0) and rising[-1] == pytest.approx(35.0)
    assert np.all(np.diff(rising) > 0)
    after = slide.resistance(slide.click_depth + slide.CLICK_WIDTH)
    assert after == pytest.approx(slide.release_fraction * 35.0)
    assert slide.resistance(slide.stroke) == pytest.approx(after)
    # Before the click the joint spring alone gives the profile: nothing is added.
    assert slide.click_force(-0.5 * slide.click_depth) == 0.0
    # After it, the added force (along +z) cancels the spring's excess over the low force.
    q = -(slide.click_depth + 0.002)
    linear = slide.preload + slide.stiffness * -q
    assert slide.click_force(q) == pytest.approx(slide.resistance(-q) - linear)
    assert slide.click_force(q) < 0.0


@pytest.mark.parametrize(
    ("task", "requirement"), [("pump_bottle", "full_force"), ("insert_plug", "seat_force")]
)
def test_the_operator_feels_the_click_and_the_force_drops(task: str, requirement: str) -> None:
    with Episode(task, seed=31, render=False) as ep:
        operator = ep.source.operator
        force, cue, times = [], [], []
        for sample in ep.samples():
            force.append(-sample.contact_wrench[2])
            cue.append(sample.progress.phase_cue)
            times.append(sample.time)
    assert ep.result.success_strict
    click = operator._click_time
    assert click is not None, "the operator never felt the click"
    force, times = np.asarray(force), np.asarray(times)
    before = force[(times > click - 1.0) & (times < click - 0.05)]
    # It pressed up to about the hidden peak force (the judge may read it), then it dropped.
    peak = ep.variation.hidden[requirement]
    assert before.max() == pytest.approx(peak, abs=0.2 * peak)
    around = force[(times >= click - 0.1) & (times <= click + 0.05)]
    assert around.min() < 0.75 * before.max()


class _HandAt:
    """A stand-in for the leader's tool point, all the click judgement reads of it."""

    def __init__(self) -> None:
        self.tool_position = np.zeros(3)


def _press(give_way, felt, hand_z, tool_z) -> float | None:
    """Feed 10 ms updates of felt force N, hand height m and seen tool height m to a pressing
    operator; the time of the click it felt, or None."""
    plan = OperatorPlan((0.5, 0.0, 0.2), 0.08, ((0.5, 0.0),), 5.0, 10.0, 60.0, 0.98, True)
    operator = ScriptedOperator(plan, np.random.default_rng(0), give_way=give_way)
    operator._phase_start = 0.0
    hand = _HandAt()
    for i, (f, h, z) in enumerate(zip(felt, hand_z, tool_z, strict=True)):
        hand.tool_position = np.array([0.5, 0.0, h])
        operator._felt_complete(0.5 + 0.01 * i, f, False, hand, np.array([0.5, 0.0, z]))
    return operator._click_time


def _sustained_then_dip(n_push: int = 40, n_dip: int = 15) -> np.ndarray:
    return np.r_[np.full(n_push, 40.0), np.full(n_dip, 20.0)]


def test_a_policy_backing_off_is_no_click_when_the_operator_watches_the_tool() -> None:
    felt = _sustained_then_dip()
    # The policy backs off: the follower's tool rises while the force falls, and the hand
    # spring, having been carried up with the leader, brings the hand back down past its peak.
    tool_z = np.r_[np.full(40, 0.070), np.linspace(0.070, 0.073, 15)]
    hand_z = np.r_[np.full(40, 0.060), np.linspace(0.060, 0.055, 15)]
    assert _press(GiveWay.HAND, felt, hand_z, tool_z) is not None  # what misfired
    assert _press(GiveWay.SEEN_TOOL, felt, hand_z, tool_z) is None
    # A latch giving way moves the tool on down as the force falls: that is a click.
    seated = np.r_[np.full(40, 0.070), np.linspace(0.070, 0.066, 15)]
    assert _press(GiveWay.SEEN_TOOL, felt, hand_z, seated) is not None


def test_a_second_takeover_starts_its_press_afresh() -> None:
    with Episode("insert_plug", seed=31, render=False) as ep:
        for _ in ep.samples():
            pass
    operator, leader = ep.source.operator, ep.source.leader
    assert operator._click_time is not None and operator.finished
    operator.give_way = GiveWay.SEEN_TOOL
    operator.reset(leader, start=Phase.CONTACT)
    assert operator.phase is Phase.CONTACT and operator._click_time is None
    assert operator.force_aim == 0.0 and not operator._felt_recent
