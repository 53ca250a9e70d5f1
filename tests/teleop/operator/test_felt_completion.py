"""The pump and the plug click before their end stop, and the operator releases on the felt
click, not on sight."""

import numpy as np
import pytest

from teleop.operator.felt_click import Role
from teleop.operator.plan import OperatorPlan
from teleop.operator.scripted import Phase, ScriptedOperator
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
    click = operator.click.click_time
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


def _press(role, felt, hand_z, tool_z, seen_done=None) -> tuple[ScriptedOperator, list[bool]]:
    """Feed 10 ms updates of felt force N, hand height m, seen tool height m and whether the
    task is seen done to a pressing operator; it and what it judged at each update."""
    plan = OperatorPlan((0.5, 0.0, 0.2), 0.08, ((0.5, 0.0),), 5.0, 10.0, 60.0, 0.98, True)
    operator = ScriptedOperator(plan, np.random.default_rng(0), role=role)
    operator._phase_start = 0.0
    hand = _HandAt()
    seen_done = np.zeros(len(felt), bool) if seen_done is None else seen_done
    judged = []
    for i, (f, h, z, seen) in enumerate(zip(felt, hand_z, tool_z, seen_done, strict=True)):
        hand.tool_position = np.array([0.5, 0.0, h])
        t = 0.5 + 0.01 * i
        judged.append(operator._felt_complete(t, f, bool(seen), hand, np.array([0.5, 0.0, z])))
    return operator, judged


def test_a_policy_backing_off_is_no_click_to_a_correcting_operator() -> None:
    felt = np.r_[np.full(40, 40.0), np.full(15, 20.0)]  # a sustained push, then a dip
    # The policy backs off: the follower's tool rises while the force falls, and the hand
    # spring, having been carried up with the leader, brings the hand back down past its peak.
    tool_z = np.r_[np.full(40, 0.070), np.linspace(0.070, 0.073, 15)]
    hand_z = np.r_[np.full(40, 0.060), np.linspace(0.060, 0.055, 15)]
    teleop, _ = _press(Role.TELEOPERATION, felt, hand_z, tool_z)
    assert teleop.click.click_time is not None  # what misfired under shared control
    correcting, _ = _press(Role.CORRECTION, felt, hand_z, tool_z)
    assert correcting.click.click_time is None
    # A latch giving way moves the tool on down as the force falls: that is felt as a click.
    seated = np.r_[np.full(40, 0.070), np.linspace(0.070, 0.066, 15)]
    correcting, _ = _press(Role.CORRECTION, felt, hand_z, seated)
    assert correcting.click.click_time is not None


def test_a_correcting_operator_trusts_a_click_only_when_it_sees_the_task_done() -> None:
    n = 140  # a click at about 0.9 s, then a second of pressing on
    felt = np.r_[np.full(40, 40.0), np.full(n - 40, 20.0)]
    give = np.r_[np.zeros(40), np.linspace(0.0, 0.004, 5), np.full(n - 45, 0.004)]
    hand_z, tool_z = 0.060 - give, 0.070 - give  # both give way: the part moved
    teleop, judged = _press(Role.TELEOPERATION, felt, hand_z, tool_z)
    assert any(judged)  # in teleoperation the feel is enough
    correcting, judged = _press(Role.CORRECTION, felt, hand_z, tool_z)
    assert not any(judged) and correcting.click.click_time is None  # felt, never seen: pressed on
    seen = np.arange(n) >= 50  # seen seated 0.1 s after the click
    correcting, judged = _press(Role.CORRECTION, felt, hand_z, tool_z, seen)
    first = judged.index(True)
    assert first < 50 + 60 * 0.5  # on the click, not after the sight-only backup (0.6 s)


def test_a_second_takeover_starts_its_press_afresh() -> None:
    with Episode("insert_plug", seed=31, render=False) as ep:
        for _ in ep.samples():
            pass
    operator, leader = ep.source.operator, ep.source.leader
    assert operator.click.click_time is not None and operator.finished
    operator.click.role = Role.CORRECTION
    operator.reset(leader, start=Phase.CONTACT)
    assert operator.phase is Phase.CONTACT and operator.click.click_time is None
    assert operator.force_aim == 0.0 and operator.click.remembered == 0
