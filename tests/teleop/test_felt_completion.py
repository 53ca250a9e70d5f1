"""The pump and the plug click before their end stop, and the operator releases on the felt
click, not on sight."""

import numpy as np
import pytest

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
